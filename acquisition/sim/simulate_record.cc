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

namespace {

// One run of SimulateRecord: the rig, the ray grids, the folders and the tally of images.
class Simulation {
 public:
  Simulation(const SimConfig& config, const fs::path& record, const fs::path& truth,
             const ProgressCallback& progress)
      : config_(config), sim_(config), record_(record), truth_(truth), progress_(progress) {
    const Rig& rig = sim_.rig();
    const int n_pairs = static_cast<int>(rig.pairs.size());
    total_ =
        (config.calibration_images
             ? static_cast<std::size_t>(n_pairs) * config.views_per_pair * 2 + rig.cameras.size()
             : 0) +
        static_cast<std::size_t>(config.frames) * rig.cameras.size();
    for (const SimCamera& cam : sim_.cameras())
      grids_.emplace_back(cam.intrinsics, config.render.supersampling);
  }
  const SimRig& sim() const { return sim_; }
  SimulateResult& result() { return result_; }

  void StereoViews(cv::FileStorage& tfs);
  void WorldViews();
  void Frames(cv::FileStorage& tfs);
  void TrueGeometry(cv::FileStorage& tfs);

 private:
  cv::Mat RenderView(const Scene& scene, const SimCamera& cam, int cam_index, std::uint64_t key) {
    RenderOptions o = config_.render;
    o.noise_key = Hash(config_.seed, key, static_cast<std::uint64_t>(cam_index));
    result_.megapixels += cam.intrinsics.width * cam.intrinsics.height * 1e-6;
    return Render(scene, cam, grids_[cam_index], o);
  }
  void Rendered(const std::string& what) {
    ++result_.images;
    Report(progress_, {"render", static_cast<std::size_t>(result_.images), total_, what});
  }
  void FrameTruth(cv::FileStorage& tfs, int f, double t, const Scene& scene, std::string& laser,
                  std::string& diameters);

  const SimConfig& config_;
  SimRig sim_;
  fs::path record_, truth_;
  const ProgressCallback& progress_;
  std::size_t total_ = 0;
  std::vector<RayGrid> grids_;
  SimulateResult result_;
};

// Stereo calibration views, per pair, each view's true board pose in the truth.
void Simulation::StereoViews(cv::FileStorage& tfs) {
  const Rig& rig = sim_.rig();
  const int n_pairs = static_cast<int>(rig.pairs.size());
  tfs << "stereo_views"
      << "[";
  for (int p = 0; p < (config_.calibration_images ? n_pairs : 0); ++p) {
    const StereoPair& pair = rig.pairs[p];
    const auto targets = sim_.StereoTargets(p);
    for (std::size_t v = 0; v < targets.size(); ++v) {
      const Scene scene = sim_.CalibrationScene(targets[v]);
      for (int cam_index : {pair.left, pair.right}) {
        const SimCamera& cam = sim_.cameras()[cam_index];
        const cv::Mat img = RenderView(scene, cam, cam_index, Hash(1000 + p, v));
        const std::string name = fmt::format("{:03d}_{}.png", v, cam.id);
        WritePng(record_ / "calibration" / "stereo" / pair.id / name, img);
        Rendered("calibration/stereo/" + pair.id + "/" + name);
      }
      tfs << "{"
          << "pair" << pair.id << "view" << static_cast<int>(v) << "T_world_board"
          << ToCv(targets[v].T_world_board.matrix()) << "}";
    }
  }
  tfs << "]";
}

// The world board, seen by every camera at once.
void Simulation::WorldViews() {
  if (!config_.calibration_images) return;
  const Scene scene = sim_.CalibrationScene(sim_.WorldTarget());
  for (std::size_t i = 0; i < sim_.cameras().size(); ++i) {
    const SimCamera& cam = sim_.cameras()[i];
    WritePng(record_ / "calibration" / "world" / (cam.id + ".png"),
             RenderView(scene, cam, static_cast<int>(i), 2000));
    Rendered("calibration/world/" + cam.id + ".png");
  }
}

// A frame's truth: its deformation and bulge peak, each section's width and axis point (the
// laser reading with its noise beside), each pair's shift.
void Simulation::FrameTruth(cv::FileStorage& tfs, int f, double t, const Scene& scene,
                            std::string& laser, std::string& diameters) {
  const Specimen& s = *scene.specimen;
  const Deformation& d = s.deformation;
  tfs << "{"
      << "frame" << f << "timestamp_s" << t << "bulge_amplitude_mm" << d.bulge_amplitude_mm
      << "bulge_height_mm" << d.bulge_height_mm << "bulge_angle_deg"
      << d.bulge_angle_rad * 180. / M_PI << "sway_top_mm" << d.sway_top_mm << "ovalization_mm"
      << d.ovalization_mm << "cycle" << sim_.CycleAt(t);
  const Specimen::RadialPeak peak = s.PeakRadialDeviation();
  tfs << "bulge_peak_mm" << peak.deviation_mm << "bulge_peak_height_mm" << peak.height_mm
      << "bulge_peak_angle_deg" << peak.angle_rad * 180. / M_PI;
  tfs << "sections"
      << "[";
  for (double h : config_.sections_mm) {
    const double D = s.WidthAlongX(h);
    const Eigen::Vector3d axis_point = s.AxisPointAt(h);
    tfs << "{"
        << "height_mm" << h << "diameter_mm" << D << "sway_mm" << s.Sway(h) << "axis_point_world"
        << ToCv(axis_point) << "}";
    diameters += fmt::format("{},{:.3f},{:g},{:.6f}\n", f, t, h, D);
    const double noise =
        config_.laser_noise_mm * Gaussian(Hash(config_.seed, 4000, static_cast<std::uint64_t>(f),
                                               static_cast<std::uint64_t>(std::llround(h * 1000))));
    laser += fmt::format("{:.3f},{:g},{:.3f}\n", t, h, D + noise);
  }
  tfs << "]";
  tfs << "pair_shift_mm"
      << "{";
  for (const StereoPair& p : sim_.rig().pairs) {
    tfs << p.id << ToCv(sim_.ShiftAt(f, sim_.rig().cameras[p.left].id));
  }
  tfs << "}"
      << "}";
}

// Every frame's images, the index, the laser readings, the true diameters and the controller's
// log.
void Simulation::Frames(cv::FileStorage& tfs) {
  std::string index = "frame,timestamp_s\n";
  std::string laser = "timestamp_s,height_mm,diameter_mm\n";
  std::string diameters = "frame,timestamp_s,height_mm,diameter_mm\n";
  tfs << "frames"
      << "[";
  for (int f = 0; f < config_.frames; ++f) {
    const Scene scene = sim_.FrameScene(f);
    const auto cams = sim_.CamerasAt(f);
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const fs::path file = record_ / "frames" / fmt::format("{:06d}", f) / (cams[i].id + ".png");
      WritePng(file, RenderView(scene, cams[i], static_cast<int>(i), Hash(3000, f)));
      Rendered(fmt::format("frames/{:06d}/{}.png", f, cams[i].id));
    }
    const double t = sim_.TimestampAt(f);
    index += fmt::format("{},{:.3f}\n", f, t);
    FrameTruth(tfs, f, t, scene, laser, diameters);
  }
  tfs << "]";
  WriteTextAtomically(record_ / "frames" / "index.csv", index);
  WriteTextAtomically(record_ / "reference" / "laser.csv", laser);
  WriteTextAtomically(truth_ / "diameters.csv", diameters);
  WriteTextAtomically(truth_ / "controller_log.csv", ControllerLog(sim_, config_));
  tfs << "controller_offset_s" << config_.controller_offset_s;
  tfs << "bulge_onset_cycle" << config_.bulge_onset_cycle << "bulge_onset_frame"
      << sim_.BulgeOnsetFrame();
}

// True cameras, pairs and specimen geometry.
void Simulation::TrueGeometry(cv::FileStorage& tfs) {
  tfs << "cameras"
      << "[";
  for (const SimCamera& cam : sim_.cameras()) {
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
  for (const StereoPair& p : sim_.rig().pairs) {
    const SimCamera& l = sim_.cameras()[p.left];
    const SimCamera& r = sim_.cameras()[p.right];
    const Eigen::Isometry3d T_right_left = r.T_world_cam.inverse() * l.T_world_cam;
    tfs << "{"
        << "id" << p.id << "left" << l.id << "right" << r.id << "R" << ToCv(T_right_left.linear())
        << "T" << ToCv(T_right_left.translation()) << "baseline_mm"
        << T_right_left.translation().norm() << "}";
  }
  tfs << "]";
  const Specimen s0 = sim_.SpecimenAt(0);
  tfs << "specimen"
      << "{"
      << "base_world" << ToCv(s0.base_world) << "axis_world" << ToCv(s0.axis) << "x_world"
      << ToCv(s0.e_x) << "radius_mm" << s0.radius_mm << "height_mm" << s0.height_mm << "}";
  tfs << "notes"
      << "pair_shift_mm is the translation applied to that pair's cameras (world frame); a "
         "cloud reconstructed with the stale calibration appears moved by -shift, so the "
         "stagger correction P_M that moves pair B onto pair A equals +shift (x and z).";
}

}  // namespace

SimulateResult SimulateRecord(const SimConfig& config, const fs::path& record,
                              const fs::path& truth, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  Simulation run(config, record, truth, progress);
  RequireEmpty(record, "record");
  RequireEmpty(truth, "truth");
  run.sim().rig().Save(record / "rig.yaml");
  {
    const fs::path tmp = truth / ".calibration.tmp.yaml";
    TrueCalibration(run.sim()).Save(tmp);
    fs::rename(tmp, truth / "calibration.yaml");
  }
  cv::FileStorage tfs((truth / "truth.yaml").string(), cv::FileStorage::WRITE);
  tfs << "preset" << config.preset << "seed" << static_cast<int>(config.seed);
  run.StereoViews(tfs);
  run.WorldViews();
  run.Frames(tfs);
  run.TrueGeometry(tfs);
  tfs.release();
  SimulateResult& result = run.result();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace tubescope::sim
