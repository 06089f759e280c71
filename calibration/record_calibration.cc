#include "calibration/record_calibration.h"

#include <fmt/core.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "calibration/calibration_report.h"
#include "calibration/circle_centres.h"
#include "calibration/image_io.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/options_json.h"
#include "core/record/pose.h"

namespace fs = std::filesystem;

namespace tubescope {

std::string ToString(ViewStatus::State s) {
  switch (s) {
    case ViewStatus::State::kUsed:
      return "used";
    case ViewStatus::State::kRejected:
      return "rejected";
    case ViewStatus::State::kDropped:
      return "dropped";
    case ViewStatus::State::kMissing:
      return "missing";
  }
  return "?";
}

namespace {

struct Job {
  fs::path file;
  const Board* board = nullptr;
  int camera = -1;  // index into the rig's cameras for stereo views (-1: world view)
  cv::Size size;
  Detection detection;
  std::string error;  // unreadable image
  bool skipped = false;
};

// Detection stops early (the remaining jobs are skipped) as soon as an image is unreadable or
// a camera has missed the board in so many of its stereo views that fewer than `min_found`
// can remain: a record without boards fails in seconds, not after every detection.
struct DetectionOutcome {
  int failed_camera = -1;  // the camera that cannot reach min_found
  int failed = 0, views = 0;
};

DetectionOutcome RunDetections(std::vector<Job>& jobs, const DetectionOptions& o, int cameras,
                               int min_found, const ProgressCallback& progress) {
  std::vector<int> views(static_cast<std::size_t>(cameras), 0);
  for (const Job& j : jobs) {
    if (j.camera >= 0) ++views[static_cast<std::size_t>(j.camera)];
  }
  std::vector<std::atomic<int>> failed(static_cast<std::size_t>(cameras));
  std::atomic<bool> stop{false};
  std::atomic<int> failed_camera{-1};
  std::atomic<std::size_t> done{0};
  cv::parallel_for_(cv::Range(0, static_cast<int>(jobs.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      Job& j = jobs[i];
      if (stop) {
        j.skipped = true;
        continue;
      }
      try {
        const cv::Mat img = ReadImage(j.file, cv::IMREAD_GRAYSCALE);
        j.size = img.size();
        j.detection = DetectBoard(img, *j.board, o);
      } catch (const InputError& e) {
        j.error = e.what_was_wrong();
        stop = true;
      }
      if (j.camera >= 0 && j.error.empty() && !j.detection.ok) {
        const std::size_t c = static_cast<std::size_t>(j.camera);
        if (views[c] - ++failed[c] < min_found) {
          int none = -1;
          failed_camera.compare_exchange_strong(none, j.camera);
          stop = true;
        }
      }
      Report(progress, {"detect", ++done, jobs.size(), j.file.filename().string()});
    }
  });
  DetectionOutcome out;
  out.failed_camera = failed_camera;
  if (out.failed_camera >= 0) {
    out.failed = failed[static_cast<std::size_t>(out.failed_camera)];
    out.views = views[static_cast<std::size_t>(out.failed_camera)];
  }
  return out;
}

Verdict Worst(Verdict a, Verdict b) { return static_cast<int>(a) > static_cast<int>(b) ? a : b; }

// good / marginal / bad for a value where lower is better; appends a note if not good.
Verdict Grade(double value, double good, double marginal, const std::string& what,
              std::vector<std::string>* notes) {
  if (value <= good) return Verdict::kGood;
  const Verdict v = value <= marginal ? Verdict::kMarginal : Verdict::kBad;
  notes->push_back(fmt::format("{} {:.3g} above {:.3g}", what, value,
                               v == Verdict::kMarginal ? good : marginal));
  return v;
}

std::string Rel(const TestRecord& r, const fs::path& p) {
  return fs::relative(p, r.root()).string();
}

// The largest calibration sigma of the right projection along x (a disparity), px.
double MaxSigmaX(const PairQuality& q) {
  double m = 0.;
  for (const ProjectionSigma& s : q.projection_sigma) m = std::max(m, s.x_px);
  return m;
}

}  // namespace

void QualityThresholds::Check() const {
  auto pair = [](const char* good_name, double good, const char* marginal_name, double marginal) {
    options::ExpectPositive(good_name, good);
    options::ExpectPositive(marginal_name, marginal);
    options::Expect(marginal >= good, marginal_name, marginal,
                    fmt::format("a number >= {} ({})", good, good_name));
  };
  pair("camera_rms_good_px", camera_rms_good_px, "camera_rms_marginal_px", camera_rms_marginal_px);
  pair("stereo_rms_good_px", stereo_rms_good_px, "stereo_rms_marginal_px", stereo_rms_marginal_px);
  pair("epipolar_good_px", epipolar_good_px, "epipolar_marginal_px", epipolar_marginal_px);
  pair("world_residual_good_mm", world_residual_good_mm, "world_residual_marginal_mm",
       world_residual_marginal_mm);
  pair("world_agreement_good_mm", world_agreement_good_mm, "world_agreement_marginal_mm",
       world_agreement_marginal_mm);
  pair("world_agreement_good_deg", world_agreement_good_deg, "world_agreement_marginal_deg",
       world_agreement_marginal_deg);
  options::ExpectInRange("coverage_good", coverage_good, 0., 1.);
  options::ExpectInRange("coverage_marginal", coverage_marginal, 0., coverage_good);
  options::ExpectInRange("views_good", views_good, 1, 10000);
}

void CalibrateOptions::Check() const {
  options::CheckWithin("detection", detection);
  options::CheckWithin("intrinsics", intrinsics);
  options::CheckWithin("thresholds", thresholds);
}

namespace {

// Circle boards of a known disc diameter: each view's detected centres (and its job's, which
// the stereo and world steps read) corrected for perspective with the camera's first
// calibration (calibration/circle_centres.h). False where nothing was corrected.
bool CorrectCircleViews(std::vector<ViewPoints>* views, const std::vector<std::size_t>& view_job,
                        std::vector<Job>* jobs, const IntrinsicsResult& r) {
  bool any = false;
  for (std::size_t k = 0; k < views->size(); ++k) {
    Job& job = (*jobs)[view_job[k]];
    const double diameter = job.board->circle_diameter_mm;
    if (job.board->type == BoardType::kChessboard || diameter <= 0.) continue;
    const double largest = CorrectCircleCentres(&(*views)[k], diameter, r.K, r.dist);
    job.detection.points = (*views)[k].image;
    log::Debug("{}: circle centres corrected for perspective by up to {:.3f} px",
               job.file.string(), largest);
    any = true;
  }
  return any;
}

}  // namespace

CalibrationSummary CalibrateRecord(const TestRecord& record, const CalibrateOptions& o,
                               const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  const Rig& rig = record.rig();
  CalibrationSummary run;
  std::map<std::string, CameraQuality> quality;
  for (const Camera& c : rig.cameras) quality[c.id].id = c.id;

  // 1. Every image to detect: stereo views of every pair, then the world views.
  std::vector<Job> jobs;
  struct PairView {
    int index;
    std::size_t job_left, job_right;
  };
  std::map<std::string, std::vector<PairView>> pair_views;
  for (const StereoPair& p : rig.pairs) {
    const std::string& l = rig.cameras[p.left].id;
    const std::string& r = rig.cameras[p.right].id;
    std::vector<fs::path> ignored;
    for (const StereoView& v : record.StereoViews(p.id, &ignored)) {
      const std::string name = fmt::format("{}/{:03d}", p.id, v.index);
      if (!v.missing.empty()) {
        const std::string msg = fmt::format("view {} dropped: no image of {} in {}", name,
                                            v.missing[0], Rel(record, record.stereo_dir(p.id)));
        log::Warn("{}", msg);
        run.warnings.push_back(msg);
        for (const auto& [cam, file] : v.images) {
          quality[cam].views.push_back(
              {name, Rel(record, file), ViewStatus::State::kMissing, "partner image missing"});
        }
        continue;
      }
      jobs.push_back({v.images.at(l), &rig.board, p.left});
      jobs.push_back({v.images.at(r), &rig.board, p.right});
      pair_views[p.id].push_back({v.index, jobs.size() - 2, jobs.size() - 1});
    }
    for (const fs::path& f : ignored) log::Debug("ignoring {}", f.string());
  }
  const auto world_files = record.WorldViews();
  std::map<std::string, std::size_t> world_job;
  for (const Camera& c : rig.cameras) {
    auto it = world_files.find(c.id);
    if (it == world_files.end()) {
      throw InputError(record.world_dir() / (c.id + ".png"), "",
                       "world board image of camera " + c.id + " is missing");
    }
    jobs.push_back({it->second, &rig.world_board});
    world_job[c.id] = jobs.size() - 1;
  }
  const DetectionOutcome detected =
      RunDetections(jobs, o.detection, static_cast<int>(rig.cameras.size()),
                    o.intrinsics.min_views - 1, progress);  // - 1: the world view counts too
  for (const Job& j : jobs) {
    if (!j.error.empty()) throw InputError(j.file, "", j.error);
  }
  if (detected.failed_camera >= 0) {
    const Camera& c = rig.cameras[static_cast<std::size_t>(detected.failed_camera)];
    throw InputError(record.stereo_dir(c.pair), "",
                     fmt::format("camera {}: no {} found in {} of its {} stereo views, so fewer "
                                 "than the {} needed can remain; detection stopped early",
                                 c.id, ToString(rig.board.type), detected.failed, detected.views,
                                 o.intrinsics.min_views - 1));
  }

  // 2. Image sizes must agree within each camera.
  std::map<std::string, std::pair<cv::Size, fs::path>> sizes;
  auto check_size = [&](const std::string& cam, const Job& j) {
    if (!j.error.empty()) throw InputError(j.file, "", j.error);
    auto [it, inserted] = sizes.emplace(cam, std::make_pair(j.size, j.file));
    if (!inserted && it->second.first != j.size) {
      throw InputError(j.file, "",
                       fmt::format("image of camera {} is {}x{} but {} is {}x{}; all images of "
                                   "one camera must have the same size",
                                   cam, j.size.width, j.size.height, it->second.second.string(),
                                   it->second.first.width, it->second.first.height));
    }
  };
  for (const StereoPair& p : rig.pairs) {
    for (const PairView& v : pair_views[p.id]) {
      check_size(rig.cameras[p.left].id, jobs[v.job_left]);
      check_size(rig.cameras[p.right].id, jobs[v.job_right]);
    }
  }
  for (const auto& [cam, j] : world_job) check_size(cam, jobs[j]);

  // 3. Intrinsics per camera from all of its accepted views.
  const std::vector<cv::Point3f> board_pts = BoardObjectPoints(rig.board);
  std::map<std::string, IntrinsicsResult> intrinsics;
  std::map<std::string, std::vector<std::pair<std::string, std::size_t>>> cam_views;
  for (const StereoPair& p : rig.pairs) {
    for (const PairView& v : pair_views[p.id]) {
      const std::string name = fmt::format("{}/{:03d}", p.id, v.index);
      cam_views[rig.cameras[p.left].id].emplace_back(name, v.job_left);
      cam_views[rig.cameras[p.right].id].emplace_back(name, v.job_right);
    }
  }
  for (const Camera& c : rig.cameras) {
    CameraQuality& q = quality[c.id];
    std::vector<ViewPoints> views;
    std::vector<std::size_t> status_index, view_job;
    for (const auto& [name, j] : cam_views[c.id]) {
      const Job& job = jobs[j];
      q.views.push_back(
          {name, Rel(record, job.file),
           job.detection.ok ? ViewStatus::State::kUsed : ViewStatus::State::kRejected,
           job.detection.message});
      if (job.detection.ok) {
        views.push_back({name, board_pts, job.detection.points});
        status_index.push_back(q.views.size() - 1);
        view_job.push_back(j);
      } else {
        run.warnings.push_back(
            fmt::format("{} view {} rejected: {}", c.id, name, job.detection.message));
      }
    }
    // The world board is a large, oblique view of the same camera: it constrains the
    // intrinsics as well (it is never dropped as an outlier by index because it goes last).
    const Job& world = jobs[world_job.at(c.id)];
    const bool use_world = world.detection.ok;
    if (use_world) {
      views.push_back({"world", DetectedObjectPoints(world.detection, rig.world_board),
                       world.detection.points});
      view_job.push_back(world_job.at(c.id));
    }
    IntrinsicsResult r = CalibrateIntrinsics(views, sizes.at(c.id).first, o.intrinsics, c.id);
    if (o.circle_perspective_correction && CorrectCircleViews(&views, view_job, &jobs, r)) {
      r = CalibrateIntrinsics(views, sizes.at(c.id).first, o.intrinsics, c.id);
    }
    if (use_world) {
      // Keep only the stereo views in the bookkeeping below.
      const int world_index = static_cast<int>(views.size()) - 1;
      for (std::size_t k = 0; k < r.kept.size(); ++k) {
        if (r.kept[k] == world_index) {
          r.kept.erase(r.kept.begin() + k);
          r.kept_error_px.erase(r.kept_error_px.begin() + k);
          break;
        }
      }
      std::erase_if(r.dropped, [&](const auto& d) { return d.first == world_index; });
      views.pop_back();
    }
    for (std::size_t k = 0; k < r.kept.size(); ++k) {
      q.views[status_index[r.kept[k]]].error_px = r.kept_error_px[k];
      const auto& pts = views[r.kept[k]].image;
      q.corners.insert(q.corners.end(), pts.begin(), pts.end());
      if (q.sample_image.empty())
        q.sample_image = record.root() / q.views[status_index[r.kept[k]]].file;
    }
    for (const auto& [index, err] : r.dropped) {
      ViewStatus& s = q.views[status_index[index]];
      s.state = ViewStatus::State::kDropped;
      s.error_px = err;
      s.reason = fmt::format("outlier: reprojection error {:.2f} px", err);
      run.warnings.push_back(
          fmt::format("{} view {} dropped as an outlier ({:.2f} px)", c.id, s.view, err));
    }
    q.views_used = static_cast<int>(r.kept.size());
    q.rms_px = r.rms_px;
    q.coverage = r.coverage;
    q.std_dev.assign(r.std_dev.begin<double>(), r.std_dev.end<double>());
    intrinsics[c.id] = r;
    CameraCalibration cal;
    cal.id = c.id;
    cal.image_size = sizes.at(c.id).first;
    cal.K = r.K;
    cal.dist = r.dist;
    cal.rms_px = r.rms_px;
    run.calibration.cameras.push_back(cal);
  }

  // 4. Stereo per pair, on views used by both cameras.
  // The stereo step's estimate of the world board view's pose per pair (with its covariance).
  std::map<std::string, Eigen::Isometry3d> world_view_pose;
  for (const StereoPair& p : rig.pairs) {
    const std::string& l = rig.cameras[p.left].id;
    const std::string& r = rig.cameras[p.right].id;
    auto used = [&](const std::string& cam, const std::string& name) {
      for (const ViewStatus& s : quality[cam].views) {
        if (s.view == name) return s.state == ViewStatus::State::kUsed;
      }
      return false;
    };
    std::vector<ViewPoints> lv, rv;
    for (const PairView& v : pair_views[p.id]) {
      const std::string name = fmt::format("{}/{:03d}", p.id, v.index);
      if (!used(l, name) || !used(r, name)) continue;
      lv.push_back({name, board_pts, jobs[v.job_left].detection.points});
      rv.push_back({name, board_pts, jobs[v.job_right].detection.points});
    }
    if (static_cast<int>(lv.size()) < o.intrinsics.min_views) {
      throw InputError(record.stereo_dir(p.id), "",
                       fmt::format("pair {} has only {} usable stereo views ({} and {} both "
                                   "detected and not outliers), need at least {}",
                                   p.id, lv.size(), l, r, o.intrinsics.min_views));
    }
    // The world board, seen by both cameras at once, is one more (large, oblique) stereo view.
    if (jobs[world_job.at(l)].detection.ok && jobs[world_job.at(r)].detection.ok) {
      Detection dl = jobs[world_job.at(l)].detection, dr = jobs[world_job.at(r)].detection;
      KeepCommonPoints(&dl, &dr);  // a dual board may show one pattern to one camera only
      if (dl.points.size() >= 4) {
        const auto world_obj = DetectedObjectPoints(dl, rig.world_board);
        lv.push_back({"world", world_obj, dl.points});
        rv.push_back({"world", world_obj, dr.points});
      }
    }
    CameraCalibration& cl = *run.calibration.Camera(l);
    CameraCalibration& cr = *run.calibration.Camera(r);
    const StereoResult s =
        CalibrateStereo(lv, rv, cl.K, cl.dist, cr.K, cr.dist, cl.image_size, o.intrinsics, p.id);
    // Keep the intrinsics the stereo step refined (consistent with R, T and rectification).
    cl.K = s.K1;
    cl.dist = s.D1;
    cr.K = s.K2;
    cr.dist = s.D2;
    PairQuality pq;
    pq.id = p.id;
    pq.views_used = static_cast<int>(s.kept.size());
    for (const auto& [index, err] : s.dropped) {
      pq.dropped.push_back(lv[index].name);
      run.warnings.push_back(fmt::format("pair {} view {} dropped as a stereo outlier ({:.2f} px)",
                                         p.id, lv[index].name, err));
    }
    pq.rms_px = s.rms_px;
    pq.baseline_mm = s.baseline_mm;
    pq.epipolar_rms_px = s.epipolar_rms_px;
    pq.epipolar_max_px = s.epipolar_max_px;
    PairCalibration pc;
    pc.id = p.id;
    pc.left = l;
    pc.right = r;
    pc.T_right_left = s.T_right_left;
    pc.rms_px = s.rms_px;
    pc.baseline_mm = s.baseline_mm;
    pc.R1 = s.R1;
    pc.R2 = s.R2;
    pc.P1 = s.P1;
    pc.P2 = s.P2;
    pc.Q = s.Q;
    if (s.covariance.ok) {
      cv::eigen2cv(s.covariance.covariance, pc.covariance);
      pc.corner_sigma_px = s.covariance.corner_sigma_px;
      if (s.covariance.gauge_covariance.size() > 0) {
        cv::eigen2cv(s.covariance.gauge_covariance, pc.world_covariance);
        world_view_pose[p.id] = PoseFromAngleAxis(s.covariance.gauge_pose).inverse();
      }
    } else {
      run.warnings.push_back("pair " + p.id + ": no calibration covariance (" +
                             s.covariance.message + ")");
    }
    run.calibration.pairs.push_back(pc);
    run.pairs.push_back(pq);
  }

  // 5. World frame: PnP per camera; per pair the stereo step's estimate of the world view's
  // pose (or triangulation + Umeyama without one), used for T_world_cam so that each pair's
  // poses stay consistent with its stereo calibration.
  for (std::size_t pi = 0; pi < rig.pairs.size(); ++pi) {
    PairCalibration& pc = run.calibration.pairs[pi];
    PairQuality& pq = run.pairs[pi];
    ViewPoints wv[2];     // each camera's own board points (PnP)
    Detection common[2];  // the points both cameras found (triangulation)
    for (int side = 0; side < 2; ++side) {
      const std::string& cam = side == 0 ? pc.left : pc.right;
      const Job& j = jobs[world_job.at(cam)];
      if (!j.detection.ok) {
        throw InputError(
            j.file, "",
            "no world board found in the image of camera " + cam + " (" + j.detection.message + ")");
      }
      wv[side] = {"world", DetectedObjectPoints(j.detection, rig.world_board), j.detection.points};
      common[side] = j.detection;
    }
    KeepCommonPoints(&common[0], &common[1]);
    if (common[0].points.size() < 4) {
      throw InputError(jobs[world_job.at(pc.left)].file, "",
                       fmt::format("pair {}: cameras {} and {} see no common part of the world "
                                   "board ({} points in common, need 4)",
                                   pc.id, pc.left, pc.right, common[0].points.size()));
    }
    CameraCalibration& cl = *run.calibration.Camera(pc.left);
    CameraCalibration& cr = *run.calibration.Camera(pc.right);
    // The stereo step's joint estimate of the world view's pose where it was kept (the one its
    // covariance describes, docs/calibration.md); else triangulation and a rigid fit.
    const auto joint = world_view_pose.find(pc.id);
    const PairWorld w = PairWorldFromBoard(
        {"world", DetectedObjectPoints(common[0], rig.world_board), common[0].points},
        {"world", DetectedObjectPoints(common[1], rig.world_board), common[1].points}, cl.K,
        cl.dist, cr.K, cr.dist, pc.T_right_left,
        joint == world_view_pose.end() ? std::nullopt
                                       : std::optional<Eigen::Isometry3d>(joint->second));
    pq.world_residual_rms_mm = w.residual_rms_mm;
    pq.world_residual_max_mm = w.residual_max_mm;
    cl.T_world_cam = w.T_world_left;
    cr.T_world_cam = w.T_world_left * pc.T_right_left.inverse();
    if (!pc.covariance.empty()) {
      Eigen::MatrixXd cov;
      cv::cv2eigen(pc.covariance, cov);
      pq.corner_sigma_px = pc.corner_sigma_px;
      pq.uncertainty_depth_mm = (cl.T_world_cam.inverse() * Eigen::Vector3d::Zero()).z();
      pq.projection_sigma = ProjectionUncertainty(
          PairParameters(cl.K, cl.dist, cr.K, cr.dist, pc.T_right_left), cov, cl.image_size,
          pq.uncertainty_depth_mm, 6, 4);
    }
    for (int side = 0; side < 2; ++side) {
      CameraCalibration& cc = side == 0 ? cl : cr;
      CameraQuality& q = quality[cc.id];
      const BoardPose pnp = PoseFromBoard(wv[side], cc.K, cc.dist);
      q.world_pnp_rms_px = pnp.rms_px;
      const PoseDelta d = PoseDifference(pnp.T_world_cam, cc.T_world_cam);
      q.world_pnp_vs_stereo_mm = d.millimetres;
      q.world_pnp_vs_stereo_deg = d.degrees;
      q.views.push_back({"world", Rel(record, jobs[world_job.at(cc.id)].file),
                         ViewStatus::State::kUsed, "", pnp.rms_px});
    }
  }

  // 6. Verdicts.
  const QualityThresholds& t = o.thresholds;
  for (const Camera& c : rig.cameras) {
    CameraQuality& q = quality[c.id];
    Verdict v =
        Grade(q.rms_px, t.camera_rms_good_px, t.camera_rms_marginal_px, "RMS error (px)", &q.notes);
    if (q.coverage < t.coverage_good) {
      const Verdict cv = q.coverage < t.coverage_marginal ? Verdict::kBad : Verdict::kMarginal;
      q.notes.push_back(fmt::format("corners cover {:.0f} % of the image (want >= {:.0f} %)",
                                    100. * q.coverage, 100. * t.coverage_good));
      v = Worst(v, cv);
    }
    if (q.views_used < t.views_good) {
      q.notes.push_back(fmt::format("{} views used (want >= {})", q.views_used, t.views_good));
      v = Worst(v, Verdict::kMarginal);
    }
    v = Worst(v, Grade(q.world_pnp_vs_stereo_mm, t.world_agreement_good_mm,
                       t.world_agreement_marginal_mm, "world pose PnP vs stereo (mm)", &q.notes));
    v = Worst(v, Grade(q.world_pnp_vs_stereo_deg, t.world_agreement_good_deg,
                       t.world_agreement_marginal_deg, "world pose PnP vs stereo (deg)", &q.notes));
    q.verdict = v;
    run.verdict = Worst(run.verdict, v);
    run.cameras.push_back(q);
    if (q.world_pnp_vs_stereo_mm > t.world_agreement_good_mm ||
        q.world_pnp_vs_stereo_deg > t.world_agreement_good_deg) {
      run.warnings.push_back(
          fmt::format("{}: world pose from PnP and from the pair's triangulation disagree by "
                      "{:.2f} mm, {:.3f} deg",
                      c.id, q.world_pnp_vs_stereo_mm, q.world_pnp_vs_stereo_deg));
    }
  }
  for (PairQuality& pq : run.pairs) {
    Verdict v = Grade(pq.rms_px, t.stereo_rms_good_px, t.stereo_rms_marginal_px, "stereo RMS (px)",
                      &pq.notes);
    v = Worst(v, Grade(pq.epipolar_rms_px, t.epipolar_good_px, t.epipolar_marginal_px,
                       "epipolar error (px)", &pq.notes));
    v = Worst(v, Grade(pq.world_residual_rms_mm, t.world_residual_good_mm,
                       t.world_residual_marginal_mm, "world residual (mm)", &pq.notes));
    pq.verdict = v;
    run.verdict = Worst(run.verdict, v);
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::string QualityJson(const CalibrationSummary& run) {
  nlohmann::json j;
  j["verdict"] = ToString(run.verdict);
  j["seconds"] = run.seconds;
  j["warnings"] = run.warnings;
  for (const CameraQuality& q : run.cameras) {
    nlohmann::json c;
    c["id"] = q.id;
    c["verdict"] = ToString(q.verdict);
    c["rms_px"] = q.rms_px;
    c["coverage"] = q.coverage;
    c["views_used"] = q.views_used;
    c["std_dev"] = q.std_dev;
    c["world_pnp_rms_px"] = q.world_pnp_rms_px;
    c["world_pnp_vs_stereo_mm"] = q.world_pnp_vs_stereo_mm;
    c["world_pnp_vs_stereo_deg"] = q.world_pnp_vs_stereo_deg;
    c["notes"] = q.notes;
    for (const ViewStatus& v : q.views) {
      c["views"].push_back({{"view", v.view},
                            {"file", v.file},
                            {"state", ToString(v.state)},
                            {"reason", v.reason},
                            {"error_px", v.error_px}});
    }
    j["cameras"].push_back(c);
  }
  for (const PairQuality& q : run.pairs) {
    j["pairs"].push_back({{"id", q.id},
                          {"verdict", ToString(q.verdict)},
                          {"rms_px", q.rms_px},
                          {"baseline_mm", q.baseline_mm},
                          {"views_used", q.views_used},
                          {"dropped", q.dropped},
                          {"epipolar_rms_px", q.epipolar_rms_px},
                          {"epipolar_max_px", q.epipolar_max_px},
                          {"world_residual_rms_mm", q.world_residual_rms_mm},
                          {"world_residual_max_mm", q.world_residual_max_mm},
                          {"corner_sigma_px", q.corner_sigma_px},
                          {"calibration_disparity_sigma_max_px", MaxSigmaX(q)},
                          {"notes", q.notes}});
  }
  return j.dump();
}

std::int64_t WriteCalibration(const TestRecord& record, const CalibrationSummary& run,
                              const CalibrateOptions& o, Database& db, std::int64_t run_id) {
  record.PrepareResults();
  const fs::path yaml = record.calibration_yaml_path();
  const fs::path tmp = yaml.parent_path() / ".calibration.yaml.tmp.yaml";
  run.calibration.Save(tmp);
  fs::rename(tmp, yaml);
  WriteCalibrationReport(record, run);
  nlohmann::json inputs;
  inputs["board"] = {{"type", ToString(record.rig().board.type)},
                     {"cols", record.rig().board.cols},
                     {"rows", record.rig().board.rows},
                     {"square_mm", record.rig().board.square_mm}};
  inputs["world_board"] = {{"type", ToString(record.rig().world_board.type)},
                           {"cols", record.rig().world_board.cols},
                           {"rows", record.rig().world_board.rows},
                           {"square_mm", record.rig().world_board.square_mm}};
  inputs["options"] = options::ToJsonValue(o);
  for (const CameraQuality& q : run.cameras) {
    for (const ViewStatus& v : q.views)
      inputs["views"][q.id].push_back({v.file, ToString(v.state)});
  }
  CalibrationRow row;
  row.run_id = run_id;
  row.yaml_path = "calibration.yaml";
  row.inputs_json = inputs.dump();
  row.quality_json = QualityJson(run);
  row.verdict = run.verdict;
  row.yaml_checksum = FileChecksum(yaml);
  return CalibrationStore(db).AddCalibration(row);
}

}  // namespace tubescope
