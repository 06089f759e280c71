// `tubescope_uncertainty_probe`: where a bench record's diameter error comes from (the sigmas'
// diagnostics, docs/uncertainty.md). On one frame of a record of tubescope_uncertainty_bench's
// directory:
//  * the world board's corners as detected against their exact projections (RMS, mean; with
//    --dump-corners every corner's error, to look for patterns), the world pose they give with
//    the exact parameters, and how far independent noise of that size would move it;
//  * pair B's pose in pair A's frame, own calibration and exact parameters, about B's axes;
//  * the frame measured (a) with its own calibration, (b) with the simulator's exact one, and
//    (c) through the calibration draws' chain with the exact calibration as the "draw"
//    (--gauge board: the world frame re-fitted from the board as the draws do; exact: the
//    exact world pose; rigid-X: pair X's own cloud moved rigidly to the exact world pose).
//    If the chain is right, (c) - (a) ~ (b) - (a) for every diameter;
//  * with --preset and --seed: the exact calibration's points against the simulator's surface by
//    height near the crossings, and the mesh's width against the truth from 100 to 200 mm, cut
//    across the fitted and across the true axis.
//
//   tubescope_uncertainty_probe --dir /tmp/tubescope-uncertainty/large-tube-218-3 --frame 2
//                               [--gauge board|exact|rigid-A|rigid-all] [--only A]
//                               [--smoothing 1.5] [--preset large-tube --seed 218]
#include <CLI/CLI.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>

#include <fmt/core.h>
#include <cstdlib>
#include <random>
#include <filesystem>

#include "acquisition/sim/sim_rig.h"
#include "analysis/cloud/cloud_filters.h"
#include "analysis/monitoring/metrics.h"
#include "analysis/pipeline/frame_pipeline.h"
#include "analysis/pipeline/measure_clouds.h"
#include "analysis/surface/sections.h"
#include "analysis/uncertainty/uncertainty.h"
#include "calibration/board_detection.h"
#include "calibration/calibration.h"
#include "calibration/calibration_covariance.h"
#include "calibration/circle_centres.h"
#include "calibration/geometric_calibration.h"
#include "calibration/image_io.h"
#include "core/record/test_record.h"

namespace fs = std::filesystem;
using namespace tubescope;

namespace {

PairClouds Reconstruct(const std::map<std::string, cv::Mat>& images, const Calibration& cal,
                       const Rig& rig, const PipelineOptions& o) {
  const PreparedCalibration prepared(cal, rig);
  PairClouds clouds;
  for (const StereoPair& p : rig.pairs) {
    const PairCalibration& c = *cal.Pair(p.id);
    const PairCloud cloud = ReconstructPair(images.at(c.left), images.at(c.right),
                                            *cal.Camera(c.left), *cal.Camera(c.right), c,
                                            rig.specimen.roi_world, o.stereo, prepared.maps(p.id));
    clouds[p.id] = FilterCloud(cloud.points, PairFilterOptions(o.filter, cloud)).points;
  }
  return clouds;
}

FrameResult Measure(const PairClouds& clouds, const Rig& rig, const PipelineOptions& o) {
  FrameResult out;
  out.reference_pair = rig.pairs.at(0).id;
  MeasureCorrected(clouds, out.reference_pair, rig, o, out);
  return out;
}

Eigen::VectorXd Parameters(const Calibration& c, const std::string& pair) {
  const PairCalibration& p = *c.Pair(pair);
  const CameraCalibration &l = *c.Camera(p.left), &r = *c.Camera(p.right);
  return PairParameters(l.K, l.dist, r.K, r.dist, p.T_right_left);
}

// The own calibration's points re-triangulated with the exact parameters and put into the
// world with the exact left camera pose (no re-fit from the board).
PairClouds ExactGauge(const PairClouds& own_clouds, const Calibration& own, const Calibration& exact) {
  PairClouds out;
  for (const auto& [id, pts] : own_clouds) {
    const PairCalibration& p = *own.Pair(id);
    const CameraCalibration &l = *own.Camera(p.left), &r = *own.Camera(p.right);
    std::vector<cv::Point3d> in;
    for (const Eigen::Vector3f& q : pts) {
      const Eigen::Vector3d c = l.T_world_cam.inverse() * q.cast<double>();
      in.push_back({c.x(), c.y(), c.z()});
    }
    std::vector<cv::Point2d> lp, rp;
    const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
    cv::projectPoints(in, zero, zero, l.K, l.dist, lp);
    cv::Mat rv;
    cv::Rodrigues(RotationCv(p.T_right_left), rv);
    cv::projectPoints(in, rv, TranslationCv(p.T_right_left), r.K, r.dist, rp);
    std::vector<Eigen::Vector2d> lpx, rpx;
    for (std::size_t i = 0; i < lp.size(); ++i) {
      lpx.emplace_back(lp[i].x, lp[i].y);
      rpx.emplace_back(rp[i].x, rp[i].y);
    }
    const auto tri = TriangulateWithParameters(Parameters(exact, id), lpx, rpx);
    const Eigen::Isometry3d T = exact.Camera(exact.Pair(id)->left)->T_world_cam;
    for (const Eigen::Vector3d& x : tri) out[id].push_back((T * x).cast<float>());
  }
  return out;
}

// Board points (world = board frame) projected into a camera.
std::vector<cv::Point2d> ProjectWorld(const CameraCalibration& c, const std::vector<cv::Point3f>& obj) {
  std::vector<cv::Point3d> in;
  for (const cv::Point3f& q : obj) {
    const Eigen::Vector3d x = c.T_world_cam.inverse() * Eigen::Vector3d(q.x, q.y, q.z);
    in.push_back({x.x(), x.y(), x.z()});
  }
  std::vector<cv::Point2d> out;
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  if (!in.empty()) cv::projectPoints(in, zero, zero, c.K, c.dist, out);
  return out;
}

// How far independent corner noise of `sigma_px` moves a pair's world pose found from the
// board's exact projections (200 trials, RMS mrad / mm).
std::pair<double, double> IndependentNoiseSpread(const CameraCalibration& cl,
                                                 const CameraCalibration& cr,
                                                 const Eigen::Isometry3d& T_right_left,
                                                 const std::vector<cv::Point3f>& obj,
                                                 double sigma_px) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0., sigma_px);
  const auto pl = ProjectWorld(cl, obj), pr = ProjectWorld(cr, obj);
  double rot2 = 0., pos2 = 0.;
  const int trials = 200;
  for (int k = 0; k < trials; ++k) {
    std::vector<cv::Point2f> nl, nr;
    for (std::size_t i = 0; i < pl.size(); ++i) {
      nl.emplace_back(static_cast<float>(pl[i].x + normal(rng)), static_cast<float>(pl[i].y + normal(rng)));
      nr.emplace_back(static_cast<float>(pr[i].x + normal(rng)), static_cast<float>(pr[i].y + normal(rng)));
    }
    const PairWorld x = PairWorldFromBoard({"world", obj, nl}, {"world", obj, nr}, cl.K, cl.dist,
                                           cr.K, cr.dist, T_right_left);
    const Eigen::Isometry3d dd = cl.T_world_cam.inverse() * x.T_world_left;
    rot2 += std::pow(1e3 * Eigen::AngleAxisd(dd.linear()).angle(), 2);
    pos2 += dd.translation().squaredNorm();
  }
  return {std::sqrt(rot2 / trials), std::sqrt(pos2 / trials)};
}

// The world board's corners as detected in each camera against their exact projections: the
// detection error `calibrate`'s world frame carries (RMS, mean), beside the calibration's
// corner sigma; and each pair's world pose found from the detected corners with the exact
// parameters, against the exact pose (the gauge's own error).
void DetectionErrors(const TestRecord& record, const Calibration& own, const Calibration& exact,
                     const DetectionOptions& detection, const std::string& dump) {
  const Rig& rig = record.rig();
  std::map<std::string, Detection> found;
  std::map<std::string, double> rms;
  for (const PairCalibration& p : exact.pairs) {
    for (const std::string& cam : {p.left, p.right}) {
      const cv::Mat img = ReadImage(record.world_dir() / (cam + ".png"), cv::IMREAD_GRAYSCALE);
      Detection d = DetectBoard(img, rig.world_board, detection);
      const std::vector<cv::Point2d> proj =
          ProjectWorld(*exact.Camera(cam), DetectedObjectPoints(d, rig.world_board));
      if (rig.world_board.circle_diameter_mm > 0.) {  // as calibrate corrects them (exactly here)
        const CameraCalibration& ce = *exact.Camera(cam);
        const auto off = CircleCentreOffsets(DetectedObjectPoints(d, rig.world_board),
                                             rig.world_board.circle_diameter_mm, ce.K, ce.dist,
                                             ce.T_world_cam.inverse());
        for (std::size_t i = 0; i < off.size(); ++i) {
          d.points[i] -= cv::Point2f(static_cast<float>(off[i].x), static_cast<float>(off[i].y));
        }
      }
      double sx = 0., sy = 0., s2 = 0.;
      FILE* f = dump.empty() ? nullptr : std::fopen((dump + "_" + cam + ".csv").c_str(), "w");
      for (std::size_t i = 0; i < proj.size(); ++i) {
        const double ex = d.points[i].x - proj[i].x, ey = d.points[i].y - proj[i].y;
        if (f) std::fprintf(f, "%d,%.3f,%.3f,%.5f,%.5f\n", d.point_ids[i], proj[i].x, proj[i].y, ex, ey);
        sx += ex, sy += ey, s2 += ex * ex + ey * ey;
      }
      if (f) std::fclose(f);
      const double n = std::max<double>(1., static_cast<double>(proj.size()));
      rms[cam] = std::sqrt(s2 / (2. * n));
      std::printf("camera %s: %zu world corners, detection error RMS %.3f px (per axis), mean "
                  "(%.3f, %.3f) px; pair %s corner sigma %.3f px\n",
                  cam.c_str(), proj.size(), rms[cam], sx / n, sy / n, p.id.c_str(),
                  own.Pair(p.id)->corner_sigma_px);
      found[cam] = d;
    }
  }
  std::map<std::string, Eigen::Isometry3d> detected_pose;
  for (const PairCalibration& p : exact.pairs) {
    Detection l = found[p.left], r = found[p.right];
    KeepCommonPoints(&l, &r);
    const CameraCalibration &cl = *exact.Camera(p.left), &cr = *exact.Camera(p.right);
    const PairWorld w = PairWorldFromBoard(
        {"world", DetectedObjectPoints(l, rig.world_board), l.points},
        {"world", DetectedObjectPoints(r, rig.world_board), r.points}, cl.K, cl.dist, cr.K,
        cr.dist, p.T_right_left);
    detected_pose[p.id] = w.T_world_left;
    // The same from the exact projections with independent noise of the detection's RMS.
    const double sigma = 0.5 * (rms[p.left] + rms[p.right]);
    const auto [rot, pos] = IndependentNoiseSpread(cl, cr, p.T_right_left,
                                                   DetectedObjectPoints(l, rig.world_board), sigma);
    std::printf("pair %s: independent %.3f px noise moves it by RMS %.3f mrad / %.3f mm\n",
                p.id.c_str(), sigma, rot, pos);
    const Eigen::Isometry3d d = cl.T_world_cam.inverse() * w.T_world_left;
    std::printf("pair %s: world pose from the detected corners with the exact parameters off by "
                "%.3f mrad / %.3f mm\n",
                p.id.c_str(), 1e3 * Eigen::AngleAxisd(d.linear()).angle(), d.translation().norm());
  }
  if (exact.pairs.size() < 2) return;
  const std::string a = exact.pairs[0].id, b = exact.pairs[1].id;
  const auto left = [](const Calibration& c, const std::string& id) {
    return c.Camera(c.Pair(id)->left)->T_world_cam;
  };
  const Eigen::Isometry3d t = left(exact, a).inverse() * left(exact, b);
  const auto report = [&](const char* what, const Eigen::Isometry3d& x) {
    const Eigen::Isometry3d d = t.inverse() * x;
    const Eigen::AngleAxisd aa(d.linear());
    const Eigen::Vector3d w = 1e3 * aa.angle() * aa.axis();
    std::printf("pair %s in pair %s's frame, %s: rotation error (%.3f, %.3f, %.3f) mrad about "
                "B's left camera axes, translation (%.3f, %.3f, %.3f) mm\n",
                b.c_str(), a.c_str(), what, w.x(), w.y(), w.z(), d.translation().x(),
                d.translation().y(), d.translation().z());
  };
  report("own calibration", left(own, a).inverse() * left(own, b));
  report("exact parameters, detected corners", detected_pose[a].inverse() * detected_pose[b]);
}

// The exact calibration's filtered points against the simulator's surface: the median signed
// distance (mm, + outside) by height band near the ±X crossings, per pair.
void SurfaceBias(const PairClouds& clouds, const sim::Specimen& specimen) {
  std::printf("signed distance to the true surface (median, mm) near the crossings:\n");
  for (const auto& [id, pts] : clouds) {
    std::map<std::pair<int, int>, std::vector<double>> bins;  // (side, height band)
    for (const Eigen::Vector3f& q : pts) {
      double theta = 0., h = 0.;
      const double d = specimen.Implicit(q.cast<double>(), &theta, &h);
      const double c = std::cos(theta);
      if (std::abs(c) < std::cos(0.3)) continue;
      bins[{c > 0. ? 1 : -1, static_cast<int>(std::floor(h / 25.))}].push_back(d);
    }
    std::vector<double> all;
    for (const Eigen::Vector3f& q : pts) all.push_back(specimen.Implicit(q.cast<double>()));
    double rms = 0.;
    for (double d : all) rms += d * d;
    rms = all.empty() ? 0. : std::sqrt(rms / all.size());
    if (!all.empty()) {
      std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
      std::printf("  pair %s: every point (%zu): median %+.4f mm, RMS %.4f mm\n", id.c_str(),
                  all.size(), all[all.size() / 2], rms);
    }
    std::map<int, std::vector<double>> by_angle;  // 0.2 rad bands, every height
    for (const Eigen::Vector3f& q : pts) {
      double theta = 0., h = 0.;
      const double d = specimen.Implicit(q.cast<double>(), &theta, &h);
      by_angle[static_cast<int>(std::floor(std::remainder(theta, 2. * M_PI) / 0.2))].push_back(d);
    }
    for (auto& [k, v] : by_angle) {
      if (v.size() < 30) continue;
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      std::printf("  pair %s angle %+.1f..%+.1f rad: %+.4f (%zu)\n", id.c_str(), 0.2 * k,
                  0.2 * k + 0.2, v[v.size() / 2], v.size());
    }
    for (auto& [k, v] : bins) {
      if (v.size() < 30) continue;
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      std::printf("  pair %s side %+d h %4d-%4d: %+.4f (%zu)\n", id.c_str(), k.first,
                  25 * k.second, 25 * k.second + 25, v[v.size() / 2], v.size());
    }
  }
}

struct ProbeArgs {
  std::string dir;
  int frame = 0;
  std::string only, gauge = "board";
  double smoothing = DetectionOptions{}.subpix_smoothing_px;
  std::string preset, dump;
  std::uint64_t seed = 0;
  bool no_curvature = false;
  int subset_radius = 0, shape_order = 1;
};

void AddOptions(CLI::App& cli, ProbeArgs& a) {
  cli.add_option("--dir", a.dir, "A bench record's directory (record/, results/, truth/)")
      ->required();
  cli.add_option("--frame", a.frame, "Frame")->capture_default_str();
  cli.add_option("--only", a.only, "Exact parameters for this pair only (else every pair)");
  cli.add_option("--gauge", a.gauge,
                 "board: the chain's world frame re-fitted from the board; "
                 "exact: the exact calibration's left camera pose")
      ->capture_default_str();
  cli.add_option("--smoothing", a.smoothing, "Detection's subpix_smoothing_px")
      ->capture_default_str();
  cli.add_option("--dump-corners", a.dump,
                 "Write each camera's world corners (id, true x y, error x y) to PREFIX_CAM.csv");
  cli.add_option("--preset", a.preset,
                 "The record's simulator preset (with --seed: the surface bias)");
  cli.add_option("--seed", a.seed, "The record's seed");
  cli.add_option("--shape-order", a.shape_order, "Stereo: the DIC shape function's order (1, 2)");
  cli.add_flag("--no-curvature-correction", a.no_curvature,
               "Stereo: without the DIC curvature correction");
  cli.add_option("--subset-radius", a.subset_radius,
                 "Stereo: the DIC subset radius (0: the default)");
}

// Each crossing against the true surface: its signed distance (mm), the true angle it lies at
// (deg, 0 and 180 on the true laser line) and the true axis's offset from the laser line (Z).
void PrintCrossings(const TriangleMesh& mesh, const SpecimenFrame& fr, const sim::Specimen& sp,
                    double h) {
  const auto crossings = MeshCrossingsAlongX(mesh, h);
  if (!crossings) return;
  const auto [xp, xn] = *crossings;
  const Eigen::Isometry3d world = fr.T_specimen_world.inverse();
  std::string line = "        ";
  for (double x : {xp, xn}) {
    double theta = 0., hh = 0.;
    const Eigen::Vector3d q = world * Eigen::Vector3d(x, h, 0.);
    const double d = sp.Implicit(q, &theta, &hh);
    const Eigen::Vector3d c = fr.T_specimen_world * sp.AxisPoint(hh);
    line += fmt::format("{}X: surface {:+.4f} mm at {:.2f} deg, true centre z {:+.3f} mm; ",
                        x > 0 ? "+" : "-", d, theta * 180. / M_PI, c.z());
  }
  std::printf("%s\n", line.c_str());
}

// The exact calibration's frame against the simulator's specimen: the surface bias, the frame's
// origin and axis, and the mesh width against the truth by height (also cut across the true
// axis).
void ProbeTrueAxis(const ProbeArgs& a, const TestRecord& record, const PairClouds& exact_clouds,
                   const FrameResult& b) {
  const Rig& rig = record.rig();
  // The preset drawn with the seed ("drawn" draws the whole rig from it).
  const sim::SimConfig config =
      sim::Preset(a.preset, a.seed, static_cast<int>(record.Frames().size()));
  const sim::Specimen sp = sim::SimRig(config).SpecimenAt(a.frame);
  SurfaceBias(exact_clouds, sp);
  const SpecimenFrame& fr = b.corrected.frame;
  const auto v3 = [](const Eigen::Vector3d& v, int digits) {
    return fmt::format("{:.{}f} {:.{}f} {:.{}f}", v.x(), digits, v.y(), digits, v.z(), digits);
  };
  std::printf("true base %s axis %s; rig base point %s; frame origin %s, axis %s\n",
              v3(sp.base_world, 3).c_str(), v3(sp.axis, 5).c_str(),
              v3(rig.specimen.base_point_world, 3).c_str(), v3(fr.origin_world, 3).c_str(),
              v3(b.corrected.cylinder.axis, 5).c_str());
  // The same mesh cut by planes perpendicular to the true (undeformed) axis instead of the
  // fitted one (rotated about the frame's origin).
  TriangleMesh turned = b.corrected.mesh.mesh;
  const Eigen::Vector3d true_axis = (fr.T_specimen_world.linear() * sp.axis).normalized();
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(true_axis, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& v : turned.vertices) v = (R * v.cast<double>()).cast<float>();
  std::printf("true axis in the specimen frame: %.5f %.5f %.5f\n", true_axis.x(), true_axis.y(),
              true_axis.z());
  std::printf("mesh width (exact calibration) against the truth by height:\n");
  for (double h = 100.; h <= 200.; h += 5.) {
    const auto w = MeshWidthAlongX(b.corrected.mesh.mesh, h);
    const auto wt = MeshWidthAlongX(turned, h);
    if (!w || !wt) continue;
    std::printf(
        "  h %5.0f: measured %.4f, truth %.4f, error %+.4f (cut across the true axis "
        "%+.4f), truth slope %+.4f mm/mm\n",
        h, *w, sp.WidthAlongX(h), *w - sp.WidthAlongX(h), *wt - sp.WidthAlongX(h),
        (sp.WidthAlongX(h + 0.5) - sp.WidthAlongX(h - 0.5)));
    PrintCrossings(b.corrected.mesh.mesh, fr, sp, h);
  }
}

// The clouds the chain measures: the own clouds moved by the draws' chain with the exact
// parameters (--only: one pair's), or (--gauge rigid-X) the own clouds of the pairs in X (a
// pair's id, or "all") moved rigidly to where the exact world pose of their left camera would
// put them, or (--gauge exact) with the exact gauge.
FrameResult MeasureChain(const ProbeArgs& a, const PairClouds& own_clouds, const Calibration& own,
                         const Calibration& exact, const Rig& rig, const PipelineOptions& o) {
  CalibrationSampler sampler(own, rig);
  sampler.SetClouds(own_clouds);
  CalibrationSampler::Drawn drawn;
  for (const std::string& id : sampler.pairs()) {
    drawn.pairs[id] = {a.only.empty() || a.only == id ? Parameters(exact, id) : sampler.Nominal(id),
                       Eigen::VectorXd()};
  }
  PairClouds moved = sampler.Apply(drawn);
  for (const auto& [id, pts] : own_clouds) {
    if (!moved.count(id)) moved[id] = pts;
  }
  PairClouds rigid = own_clouds;
  if (a.gauge.rfind("rigid-", 0) == 0) {
    const std::string which = a.gauge.substr(6);
    for (auto& [id, pts] : rigid) {
      if (which != "all" && which != id) continue;
      const Eigen::Isometry3d T = (exact.Camera(exact.Pair(id)->left)->T_world_cam *
                                   own.Camera(own.Pair(id)->left)->T_world_cam.inverse());
      for (Eigen::Vector3f& q : pts) q = (T * q.cast<double>()).cast<float>();
    }
  }
  return a.gauge == "exact"                ? Measure(ExactGauge(own_clouds, own, exact), rig, o)
         : a.gauge.rfind("rigid-", 0) == 0 ? Measure(rigid, rig, o)
                                           : Measure(moved, rig, o);
}

// The radii, shifts and each section's error: own calibration, exact, and the chain.
void PrintComparison(int frame, double timestamp_s, const std::vector<LaserReading>& truth,
                     const FrameResult& a, const FrameResult& b, const FrameResult& c) {
  std::printf("frame %d: radius own %.4f, exact %.4f, chain %.4f mm\n", frame,
              a.corrected.cylinder.radius_mm, b.corrected.cylinder.radius_mm,
              c.corrected.cylinder.radius_mm);
  for (const auto& [id, s] : a.stagger) {
    std::printf("shift %s: own (%.4f, %.4f), exact (%.4f, %.4f), chain (%.4f, %.4f)\n", id.c_str(),
                s.shift.x(), s.shift.z(), b.stagger.at(id).shift.x(), b.stagger.at(id).shift.z(),
                c.stagger.at(id).shift.x(), c.stagger.at(id).shift.z());
  }
  std::printf("%8s %9s %9s %9s %9s %9s\n", "height", "err own", "err exact", "err chain",
              "exact-own", "chain-own");
  for (std::size_t s = 0; s < a.corrected.sections.size(); ++s) {
    const Section& x = a.corrected.sections[s];
    const auto ref = ReferenceAt(truth, timestamp_s, x.height_mm);
    if (!ref || !x.mesh_width_mm || s >= b.corrected.sections.size() ||
        s >= c.corrected.sections.size())
      continue;
    const auto& y = b.corrected.sections[s].mesh_width_mm;
    const auto& z = c.corrected.sections[s].mesh_width_mm;
    if (!y || !z) continue;
    std::printf("%8.0f %9.4f %9.4f %9.4f %9.4f %9.4f\n", x.height_mm, *x.mesh_width_mm - *ref,
                *y - *ref, *z - *ref, *y - *x.mesh_width_mm, *z - *x.mesh_width_mm);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "Does the calibration draws' chain respond to a calibration error as the pipeline does?"};
  ProbeArgs a;
  AddOptions(cli, a);
  CLI11_PARSE(cli, argc, argv);
  const fs::path root(a.dir);
  const TestRecord record = TestRecord::Open(root / "record", root / "results");
  const Rig& rig = record.rig();
  const Calibration own = Calibration::Load(root / "results" / "calibration.yaml");
  const Calibration exact = Calibration::Load(root / "truth" / "calibration.yaml");
  const auto truth = ReadDiameterCsv(root / "truth" / "diameters.csv");
  const FrameEntry e = record.Frames().at(static_cast<std::size_t>(a.frame));
  std::map<std::string, cv::Mat> images;
  for (const auto& [camera, file] : e.images)
    images[camera] = ReadImage(file, cv::IMREAD_UNCHANGED);
  PipelineOptions o;
  if (a.no_curvature) o.stereo.curvature_correction = false;
  if (a.subset_radius > 0) o.stereo.dic.subset_radius = a.subset_radius;
  o.stereo.dic.shape_order = a.shape_order;
  const PairClouds own_clouds = Reconstruct(images, own, rig, o);
  const FrameResult fa = Measure(own_clouds, rig, o);
  const PairClouds exact_clouds = Reconstruct(images, exact, rig, o);
  const FrameResult fb = Measure(exact_clouds, rig, o);
  if (!a.preset.empty()) ProbeTrueAxis(a, record, exact_clouds, fb);
  const FrameResult fc = MeasureChain(a, own_clouds, own, exact, rig, o);
  DetectionOptions detection;
  detection.subpix_smoothing_px = a.smoothing;
  DetectionErrors(record, own, exact, detection, a.dump);
  PrintComparison(a.frame, e.timestamp_s, truth, fa, fb, fc);
  return 0;
}
