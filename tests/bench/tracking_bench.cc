// `tubescope_tracking_bench`: material points followed through a simulated record by one pair
// (analysis/tracking), against the simulator's truth at every frame: points followed, the
// displacement error per component (radial, tangential, axial in the specimen's frame at the
// reference), the strain error per window size (hoop, axial; RMS, max, the share within the
// issue's bar of 200 microstrain + 3 % of the true value), and the time per stage. The exact
// calibration; the grid is every --grid-px pixels of the left camera where both cameras see the
// tube within 60°. Pair B's cameras are knocked mid-test in most presets: its points then carry
// the knock (no stagger correction here), so the default is pair A.
//
//   tubescope_tracking_bench [--preset default] [--seed 1] [--frames 0] [--pair 0]
//                            [--grid-px 14] [--windows 15,20,30,40] [--dir D]
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/core.h>

#include "acquisition/sim/material_truth.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/true_calibration.h"
#include "analysis/tracking/stereo_tracks.h"
#include "analysis/tracking/surface_strain.h"
#include "core/record/test_record.h"
#include "tests/bench/bench_record.h"

namespace {

using namespace tubescope;
namespace fs = std::filesystem;

struct Material {
  cv::Point pixel;
  double theta = 0., h = 0.;
};

double Rms(const std::vector<double>& v) {
  double s = 0.;
  for (double x : v) s += x * x;
  return v.empty() ? 0. : std::sqrt(s / v.size());
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0.;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// The left camera's grid points on the tube that both cameras see.
std::vector<Material> Grid(const sim::SimCamera& left, const sim::SimCamera& right,
                           const sim::Specimen& s, int step, int r) {
  std::vector<Material> out;
  for (int y = 2 * r; y < left.intrinsics.height - 2 * r; y += step) {
    for (int x = 2 * r; x < left.intrinsics.width - 2 * r; x += step) {
      const auto m = sim::SeenMaterialPoint(left, s, {x, y}, r);
      if (m && sim::FacesCamera(right, s, m->world, m->h, 60.)) {
        out.push_back({{x, y}, m->theta, m->h});
      }
    }
  }
  return out;
}

// Displacement error per component in the specimen's frame at the reference (radial n,
// tangential n x a, axial a).
void DisplacementErrors(const std::vector<Material>& pts,
                        const std::vector<std::optional<Eigen::Vector3d>>& ref,
                        const std::vector<std::optional<Eigen::Vector3d>>& cur,
                        const sim::Specimen& s0, const sim::Specimen& st, double out[3]) {
  std::vector<double> e[3];
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!ref[i] || !cur[i]) continue;
    const Eigen::Vector3d d =
        (*cur[i] - *ref[i]) - sim::MaterialDisplacement(s0, st, pts[i].theta, pts[i].h);
    const Eigen::Vector3d p = s0.SurfacePoint(pts[i].theta, pts[i].h);
    const Eigen::Vector3d n = (p - s0.AxisPoint(pts[i].h)).normalized();
    e[0].push_back(d.dot(n));
    e[1].push_back(d.dot(n.cross(s0.axis)));
    e[2].push_back(d.dot(s0.axis));
  }
  for (int k = 0; k < 3; ++k) out[k] = Rms(e[k]);
}

void PrintStrain(const std::vector<Material>& pts,
                 const std::vector<std::optional<Eigen::Vector3d>>& ref,
                 const std::vector<std::optional<Eigen::Vector3d>>& cur, const sim::Specimen& s0,
                 const sim::Specimen& st, double window) {
  StrainOptions o;
  o.window_mm = window;
  const auto strains = SurfaceStrains(ref, cur, s0.base_world, s0.axis, o);
  std::vector<double> hoop, axial, true_hoop;
  int within = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!strains[i].ok) continue;
    const sim::SurfaceStrain t = sim::MaterialStrain(s0, st, pts[i].theta, pts[i].h);
    hoop.push_back(strains[i].e_hoop - t.e_hoop);
    axial.push_back(strains[i].e_axial - t.e_axial);
    true_hoop.push_back(t.e_hoop);
    within += std::abs(hoop.back()) <= 200e-6 + 0.03 * std::abs(t.e_hoop) &&
              std::abs(axial.back()) <= 200e-6 + 0.03 * std::abs(t.e_axial);
  }
  std::printf(
      "    window %4.0f mm: %5zu points, hoop RMS %6.0f max %6.0f, axial RMS %6.0f max %6.0f "
      "(true hoop RMS %6.0f) microstrain; %5.1f %% within the bar\n",
      window, hoop.size(), 1e6 * Rms(hoop), 1e6 * MaxAbs(hoop), 1e6 * Rms(axial),
      1e6 * MaxAbs(axial), 1e6 * Rms(true_hoop), hoop.empty() ? 0. : 100. * within / hoop.size());
}

cv::Mat Image(const TestRecord& record, int frame, const std::string& camera) {
  return cv::imread(record.frame_image(frame, camera).string(), cv::IMREAD_GRAYSCALE);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Material points and strain of one pair against the simulator's truth"};
  std::string preset = "default", dir;
  std::uint64_t seed = 1;
  int frames = 0, pair = 0, grid_px = 14;
  std::vector<double> windows{15., 20., 30., 40.};
  app.add_option("--preset", preset, "Simulator preset")->capture_default_str();
  app.add_option("--seed", seed, "Preset seed")->capture_default_str();
  app.add_option("--frames", frames, "Frames (0: the preset's)")->capture_default_str();
  app.add_option("--pair", pair, "Pair index (0 = A)")->capture_default_str();
  app.add_option("--grid-px", grid_px, "Grid step on the left camera (px)")->capture_default_str();
  app.add_option("--windows", windows, "Strain windows to compare (mm)")->delimiter(',');
  app.add_option("--dir", dir, "Where the record is rendered once (default under /tmp)");
  CLI11_PARSE(app, argc, argv);
  try {
    const sim::SimConfig config = sim::Preset(preset, seed, frames);
    if (dir.empty())
      dir = fmt::format("/tmp/tubescope-bench/tracking-{}-{}-{}", preset, seed, config.frames);
    bench::RenderOnce(config, dir);
    const TestRecord record = TestRecord::Open(fs::path(dir) / "record");
    const sim::SimRig rig(config);
    const Calibration cal = sim::TrueCalibration(rig);
    const sim::SimCamera& left = rig.cameras().at(2 * pair);
    const sim::SimCamera& right = rig.cameras().at(2 * pair + 1);
    const sim::Specimen s0 = rig.SpecimenAt(0);
    const TrackOptions options;
    const std::vector<Material> pts = Grid(left, right, s0, grid_px, options.subset_radius);
    std::vector<cv::Point> centres;
    for (const Material& m : pts) centres.push_back(m.pixel);
    // The right matches start from the nominal cylinder on the axis at rest.
    const std::vector<SubsetWarp> start =
        RightStartsFromCylinder(*cal.Camera(left.id), *cal.Camera(right.id), centres, s0.base_world,
                                s0.axis, 0.5 * config.nominal_diameter_mm);
    std::printf("%s seed %llu, pair %d, %zu grid points every %d px\n", preset.c_str(),
                static_cast<unsigned long long>(seed), pair, pts.size(), grid_px);
    auto t0 = std::chrono::steady_clock::now();
    StereoTracks tracks(Image(record, 0, left.id), Image(record, 0, right.id), centres, start,
                        *cal.Camera(left.id), *cal.Camera(right.id), options);
    const double setup_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("reference subsets: %.2f s\n", setup_s);
    std::printf("%5s %8s %6s %10s | %-30s\n", "frame", "followed", "lost", "track s",
                "displacement error RMS mm (radial tangential axial)");
    std::vector<std::optional<Eigen::Vector3d>> reference;
    for (int f = 0; f < config.frames; ++f) {
      const cv::Mat l = Image(record, f, left.id), r = Image(record, f, right.id);
      t0 = std::chrono::steady_clock::now();
      const StereoTrackFrame out = tracks.Next(f, l, r);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (f == 0) reference = out.world;
      const sim::Specimen st = rig.SpecimenAt(f);
      double e[3];
      DisplacementErrors(pts, reference, out.world, s0, st, e);
      std::printf("%5d %8d %6zu %10.2f | %9.4f %11.4f %9.4f\n", f, out.tracked,
                  pts.size() - out.tracked, s, e[0], e[1], e[2]);
      if (f == 0) continue;
      for (double w : windows) PrintStrain(pts, reference, out.world, s0, st, w);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tubescope_tracking_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
