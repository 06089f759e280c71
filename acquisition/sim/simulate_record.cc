#include "acquisition/sim/simulate_record.h"

#include <fmt/core.h>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>

#include "acquisition/sim/render.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/true_calibration.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace fs = std::filesystem;

namespace tubescope::sim {
namespace {

void RequireEmpty(const fs::path& dir, const char* what) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec))) {
    throw Error(dir.string() + ": " + what +
                " folder already exists and is not empty; choose a new folder (nothing was "
                "overwritten)");
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create " + what + " folder: " + ec.message());
}

void WritePng(const fs::path& file, const cv::Mat& image) {
  WriteAtomically(file, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 3})) {
      throw Error(file.string() + ": cannot write PNG");
    }
  });
}

cv::Mat ToCv(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

double Gaussian(std::uint64_t h) {
  const double u1 = std::max(HashUniform(h), 1e-300), u2 = HashUniform(Hash(h, 1));
  return std::sqrt(-2. * std::log(u1)) * std::cos(2. * M_PI * u2);
}

// The loading frame's log as an MTS TestSuite-style CSV export (docs/load-history.md): title
// lines, a quoted header, a units row; the force in N, time on the controller's clock.
std::string ControllerLog(const SimRig& sim, const SimConfig& c) {
  std::string s = fmt::format(
      "\"MTS TestSuite\",\"TubeScope simulator\"\n\"Test Run Name:\",\"{} seed {}\"\n"
      "\"Specimen:\",\"CFST column, {:g} mm\"\n\n"
      "\"Time\",\"Lateral Displacement\",\"Lateral Force\",\"Cycle Count\"\n"
      "\"sec\",\"mm\",\"N\",\"cycles\"\n",
      c.preset, c.seed, c.nominal_diameter_mm);
  const double end = sim.TimestampAt(std::max(0, c.frames - 1)) - c.controller_offset_s + 10.;
  const int n = static_cast<int>(std::floor(end / c.controller_sample_s)) + 1;
  std::vector<double> camera_times;
  for (int i = 0; i < n; ++i) camera_times.push_back(i * c.controller_sample_s + c.controller_offset_s);
  const std::vector<double> force = sim.LateralForce(camera_times);
  for (int i = 0; i < n; ++i) {
    const double t = i * c.controller_sample_s, camera_t = camera_times[i];
    const double d = sim.DisplacementAt(camera_t) + 0.;  // (no "-0")
    s += fmt::format("\"{:.3f}\",\"{:.4f}\",\"{:.1f}\",\"{}\"\n", t, d, 1e3 * force[i] + 0.,
                     sim.CycleAt(camera_t));
  }
  return s;
}

}  // namespace

fs::path DefaultTruthDir(const fs::path& record) {
  fs::path r = fs::absolute(record).lexically_normal();
  if (!r.has_filename()) r = r.parent_path();
  return r.parent_path() / (r.filename().string() + ".truth");
}

SimulateResult SimulateRecord(const SimConfig& config, const fs::path& record,
                              const fs::path& truth, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  SimRig sim(config);
  const Rig& rig = sim.rig();
  RequireEmpty(record, "record");
  RequireEmpty(truth, "truth");

  const int n_pairs = static_cast<int>(rig.pairs.size());
  const std::size_t total =
      (config.calibration_images
           ? static_cast<std::size_t>(n_pairs) * config.views_per_pair * 2 + rig.cameras.size()
           : 0) +
      static_cast<std::size_t>(config.frames) * rig.cameras.size();
  SimulateResult result;
  auto rendered = [&](const std::string& what) {
    ++result.images;
    Report(progress, {"render", static_cast<std::size_t>(result.images), total, what});
  };

  std::vector<RayGrid> grids;
  for (const SimCamera& cam : sim.cameras())
    grids.emplace_back(cam.intrinsics, config.render.supersampling);
  auto render = [&](const Scene& scene, const SimCamera& cam, int cam_index, std::uint64_t key) {
    RenderOptions o = config.render;
    o.noise_key = Hash(config.seed, key, static_cast<std::uint64_t>(cam_index));
    result.megapixels += cam.intrinsics.width * cam.intrinsics.height * 1e-6;
    return Render(scene, cam, grids[cam_index], o);
  };

  rig.Save(record / "rig.yaml");
  {
    const fs::path tmp = truth / ".calibration.tmp.yaml";
    TrueCalibration(sim).Save(tmp);
    fs::rename(tmp, truth / "calibration.yaml");
  }

  // Stereo calibration views, per pair.
  cv::FileStorage tfs((truth / "truth.yaml").string(), cv::FileStorage::WRITE);
  tfs << "preset" << config.preset << "seed" << static_cast<int>(config.seed);
  tfs << "stereo_views"
      << "[";
  for (int p = 0; p < (config.calibration_images ? n_pairs : 0); ++p) {
    const StereoPair& pair = rig.pairs[p];
    const auto targets = sim.StereoTargets(p);
    for (std::size_t v = 0; v < targets.size(); ++v) {
      const Scene scene = sim.CalibrationScene(targets[v]);
      for (int cam_index : {pair.left, pair.right}) {
        const SimCamera& cam = sim.cameras()[cam_index];
        const cv::Mat img = render(scene, cam, cam_index, Hash(1000 + p, v));
        const std::string name = fmt::format("{:03d}_{}.png", v, cam.id);
        WritePng(record / "calibration" / "stereo" / pair.id / name, img);
        rendered("calibration/stereo/" + pair.id + "/" + name);
      }
      tfs << "{"
          << "pair" << pair.id << "view" << static_cast<int>(v) << "T_world_board"
          << ToCv(targets[v].T_world_board.matrix()) << "}";
    }
  }
  tfs << "]";

  // World board, seen by every camera at once.
  if (config.calibration_images) {
    const Scene scene = sim.CalibrationScene(sim.WorldTarget());
    for (std::size_t i = 0; i < sim.cameras().size(); ++i) {
      const SimCamera& cam = sim.cameras()[i];
      WritePng(record / "calibration" / "world" / (cam.id + ".png"),
               render(scene, cam, static_cast<int>(i), 2000));
      rendered("calibration/world/" + cam.id + ".png");
    }
  }

  // Frames.
  std::string index = "frame,timestamp_s\n";
  std::string laser = "timestamp_s,height_mm,diameter_mm\n";
  std::string diameters = "frame,timestamp_s,height_mm,diameter_mm\n";
  tfs << "frames"
      << "[";
  for (int f = 0; f < config.frames; ++f) {
    const Scene scene = sim.FrameScene(f);
    const auto cams = sim.CamerasAt(f);
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const fs::path file = record / "frames" / fmt::format("{:06d}", f) / (cams[i].id + ".png");
      WritePng(file, render(scene, cams[i], static_cast<int>(i), Hash(3000, f)));
      rendered(fmt::format("frames/{:06d}/{}.png", f, cams[i].id));
    }
    const double t = sim.TimestampAt(f);
    index += fmt::format("{},{:.3f}\n", f, t);
    const Specimen& s = *scene.specimen;
    const Deformation& d = s.deformation;
    tfs << "{"
        << "frame" << f << "timestamp_s" << t << "bulge_amplitude_mm" << d.bulge_amplitude_mm
        << "bulge_height_mm" << d.bulge_height_mm << "bulge_angle_deg"
        << d.bulge_angle_rad * 180. / M_PI << "sway_top_mm" << d.sway_top_mm << "ovalization_mm"
        << d.ovalization_mm << "cycle" << sim.CycleAt(t);
    const Specimen::RadialPeak peak = s.PeakRadialDeviation();
    tfs << "bulge_peak_mm" << peak.deviation_mm << "bulge_peak_height_mm" << peak.height_mm
        << "bulge_peak_angle_deg" << peak.angle_rad * 180. / M_PI;
    tfs << "sections"
        << "[";
    for (double h : config.sections_mm) {
      const double D = s.WidthAlongX(h);
      const Eigen::Vector3d axis_point = s.AxisPoint(h);
      tfs << "{"
          << "height_mm" << h << "diameter_mm" << D << "sway_mm" << s.Sway(h) << "axis_point_world"
          << ToCv(axis_point) << "}";
      diameters += fmt::format("{},{:.3f},{:g},{:.6f}\n", f, t, h, D);
      const double noise = config.laser_noise_mm *
                           Gaussian(Hash(config.seed, 4000, static_cast<std::uint64_t>(f),
                                         static_cast<std::uint64_t>(std::llround(h * 1000))));
      laser += fmt::format("{:.3f},{:g},{:.3f}\n", t, h, D + noise);
    }
    tfs << "]";
    tfs << "pair_shift_mm"
        << "{";
    for (const StereoPair& p : rig.pairs) {
      tfs << p.id << ToCv(sim.ShiftAt(f, rig.cameras[p.left].id));
    }
    tfs << "}"
        << "}";
  }
  tfs << "]";
  WriteTextAtomically(record / "frames" / "index.csv", index);
  WriteTextAtomically(record / "reference" / "laser.csv", laser);
  WriteTextAtomically(truth / "diameters.csv", diameters);
  WriteTextAtomically(truth / "controller_log.csv", ControllerLog(sim, config));
  tfs << "controller_offset_s" << config.controller_offset_s;
  tfs << "bulge_onset_cycle" << config.bulge_onset_cycle << "bulge_onset_frame"
      << sim.BulgeOnsetFrame();

  // True cameras, pairs and specimen geometry.
  tfs << "cameras"
      << "[";
  for (const SimCamera& cam : sim.cameras()) {
    const Intrinsics& in = cam.intrinsics;
    tfs << "{"
        << "id" << cam.id << "image_size"
        << "[:" << in.width << in.height << "]"
        << "K" << ToCv(in.K()) << "dist"
        << cv::Mat(1, 5, CV_64F, const_cast<double*>(in.dist.data())).clone() << "T_world_cam"
        << ToCv(cam.T_world_cam.matrix()) << "}";
  }
  tfs << "]";
  tfs << "pairs"
      << "[";
  for (const StereoPair& p : rig.pairs) {
    const SimCamera& l = sim.cameras()[p.left];
    const SimCamera& r = sim.cameras()[p.right];
    const Eigen::Isometry3d T_right_left = r.T_world_cam.inverse() * l.T_world_cam;
    tfs << "{"
        << "id" << p.id << "left" << l.id << "right" << r.id << "R" << ToCv(T_right_left.linear())
        << "T" << ToCv(T_right_left.translation()) << "baseline_mm"
        << T_right_left.translation().norm() << "}";
  }
  tfs << "]";
  const Specimen s0 = sim.SpecimenAt(0);
  tfs << "specimen"
      << "{"
      << "base_world" << ToCv(s0.base_world) << "axis_world" << ToCv(s0.axis) << "x_world"
      << ToCv(s0.e_x) << "radius_mm" << s0.radius_mm << "height_mm" << s0.height_mm << "}";
  tfs << "notes"
      << "pair_shift_mm is the translation applied to that pair's cameras (world frame); a "
         "cloud reconstructed with the stale calibration appears moved by -shift, so the "
         "stagger correction P_M that moves pair B onto pair A equals +shift (x and z).";
  tfs.release();

  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace tubescope::sim
