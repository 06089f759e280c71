// Where along each pair's arc do the DIC matcher's disparities err, and how much of it is the
// affine subset's curvature bias? For every point of one frame of a bench record (exact
// calibration): its disparity error against the simulator's surface with and without the
// curvature correction, the bias the affine model predicts from the true disparity field's
// curvature, the correction the matcher applied, and the points' matching sigma along the
// surface normal (mm: what a sigma fit weight would see), by angle around the tube.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "acquisition/sim/sim_rig.h"
#include "analysis/stereo/stereo_reconstruction.h"
#include "app/mode_option.h"
#include "calibration/calibration.h"
#include "calibration/image_io.h"
#include "core/record/test_record.h"

namespace fs = std::filesystem;
using namespace tubescope;

namespace {

struct RectFrame {
  Eigen::Isometry3d world_rect, rect_world;
  double f, cx, cy, fb;
};

RectFrame RectOf(const Calibration& cal, const PairCalibration& pc) {
  RectFrame r;
  r.world_rect = WorldFromRectified(*cal.Camera(pc.left), pc);
  r.rect_world = r.world_rect.inverse();
  r.f = pc.P1.at<double>(0, 0), r.cx = pc.P1.at<double>(0, 2), r.cy = pc.P1.at<double>(1, 2);
  r.fb = -pc.P2.at<double>(0, 3);
  return r;
}

// The true disparity at rectified left pixel (x, y): the pixel's ray against the surface.
std::optional<double> TrueDisparity(const RectFrame& r, const sim::Specimen& s, double x,
                                    double y) {
  const Eigen::Vector3d dir =
      r.world_rect.linear() * Eigen::Vector3d((x - r.cx) / r.f, (y - r.cy) / r.f, 1.).normalized();
  const sim::Ray ray{r.world_rect.translation(), dir};
  const auto t = s.Intersect(ray, 1e5);
  if (!t) return std::nullopt;
  return r.fb / (r.rect_world * (ray.origin + *t * ray.dir)).z();
}

struct Bin {
  int n = 0;
  double e = 0., predicted = 0.;
  double radial_sigma = 0.;  // sum of each point's matching sigma along the surface normal, mm
};

// Per 0.2 rad of angle: mean disparity error and the affine model's predicted bias.
std::map<int, Bin> Errors(const PairCloud& c, const RectFrame& r, const sim::Specimen& s,
                          int radius) {
  std::map<int, Bin> bins;
  const double k2 = radius * (radius + 1) / 3.;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3d w = c.points[i].cast<double>();
    double theta = 0.;
    if (std::abs(s.Implicit(w, &theta)) > 1.) continue;
    const Eigen::Vector3d q = r.rect_world * w;
    const double x = r.f * q.x() / q.z() + r.cx, y = r.f * q.y() / q.z() + r.cy;
    const auto d0 = TrueDisparity(r, s, x, y);
    const auto xm = TrueDisparity(r, s, x - 2., y), xp = TrueDisparity(r, s, x + 2., y);
    const auto ym = TrueDisparity(r, s, x, y - 2.), yp = TrueDisparity(r, s, x, y + 2.);
    if (!d0 || !xm || !xp || !ym || !yp) continue;
    const double z_true = r.fb / *d0;
    if (std::abs(z_true - q.z()) > 3.) continue;
    const double curvature = (*xm - 2. * *d0 + *xp + *ym - 2. * *d0 + *yp) / 4.;
    Bin& b = bins[static_cast<int>(std::floor(std::remainder(theta, 2. * M_PI) / 0.2))];
    ++b.n;
    b.e += c.disparity_px[i] - *d0;
    // The point moves along dP/dd = -(P - C) / d for a disparity error: its normal part.
    Eigen::Vector3d normal;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d h = 0.01 * Eigen::Vector3d::Unit(a);
      normal[a] = s.Implicit(w + h) - s.Implicit(w - h);
    }
    const Eigen::Vector3d ray = w - r.world_rect.translation();
    b.radial_sigma += std::abs(ray.dot(normal.normalized())) / c.disparity_px[i] * c.sigma_px[i];
    b.predicted += 0.5 * curvature * k2;
  }
  return bins;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "The DIC matcher's disparity error by angle around the tube, against the affine "
      "subset's curvature bias (one frame of a bench record, exact calibration)"};
  std::string dir, preset = "default";
  int frame = 0;
  std::uint64_t seed = 1;
  StereoOptions o;
  o.matcher = Matcher::kDic;
  cli.add_option("--dir", dir, "A bench record's directory (record/, truth/)")->required();
  cli.add_option("--frame", frame, "Frame")->capture_default_str();
  cli.add_option("--preset", preset, "The record's simulator preset")->capture_default_str();
  cli.add_option("--seed", seed, "The record's seed")->capture_default_str();
  cli.add_option("--subset-radius", o.dic.subset_radius, "DIC subset radius")
      ->capture_default_str();
  app::AddModeOption(cli, "--dic-images", o.dic_images,
                     "rectified or raw (the \"predicted\" column is in "
                     "rectified px: for raw it is the rectified subset's bias)");
  CLI11_PARSE(cli, argc, argv);
  const fs::path root(dir);
  const TestRecord record = TestRecord::Open(root / "record", root / "results");
  const Calibration exact = Calibration::Load(root / "truth" / "calibration.yaml");
  const FrameEntry e = record.Frames().at(static_cast<std::size_t>(frame));
  // The preset drawn with the seed ("drawn" draws the whole rig from it).
  const sim::SimConfig config =
      sim::Preset(preset, seed, static_cast<int>(record.Frames().size()));
  const sim::Specimen s = sim::SimRig(config).SpecimenAt(frame);
  for (const StereoPair& p : record.rig().pairs) {
    const PairCalibration& pc = *exact.Pair(p.id);
    const cv::Mat l = ReadImage(e.images.at(record.rig().cameras[p.left].id), cv::IMREAD_UNCHANGED);
    const cv::Mat rimg =
        ReadImage(e.images.at(record.rig().cameras[p.right].id), cv::IMREAD_UNCHANGED);
    StereoOptions off = o;
    off.curvature_correction = false;
    const Box& roi = record.rig().specimen.roi_world;
    const PairCloud con =
        ReconstructPair(l, rimg, *exact.Camera(pc.left), *exact.Camera(pc.right), pc, roi, o);
    const PairCloud coff =
        ReconstructPair(l, rimg, *exact.Camera(pc.left), *exact.Camera(pc.right), pc, roi, off);
    const RectFrame r = RectOf(exact, pc);
    const auto on = Errors(con, r, s, o.dic.subset_radius);
    const auto bare = Errors(coff, r, s, o.dic.subset_radius);
    std::printf("pair %s (grid step %d px): disparity error, px (mean per 0.2 rad)\n", p.id.c_str(),
                con.grid_step_px);
    std::printf("%16s %6s %10s %10s %10s %10s %10s %12s\n", "angle rad", "n", "uncorr.",
                "predicted", "unexpl.", "corrected", "applied", "sigma_n mm");
    for (const auto& [k, b] : bare) {
      if (b.n < 30) continue;
      const auto c = on.find(k);
      const double eb = b.e / b.n, pred = b.predicted / b.n;
      const double ec = c == on.end() || c->second.n == 0 ? NAN : c->second.e / c->second.n;
      const double sn =
          c == on.end() || c->second.n == 0 ? NAN : c->second.radial_sigma / c->second.n;
      std::printf("   %+.1f..%+.1f %6d %+10.4f %+10.4f %+10.4f %+10.4f %+10.4f %12.4f\n", 0.2 * k,
                  0.2 * k + 0.2, b.n, eb, pred, eb - pred, ec, eb - ec, sn);
    }
  }
  return 0;
}
