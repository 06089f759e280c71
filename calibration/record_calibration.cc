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
#include "core/record/pose.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/options_json.h"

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

namespace {

struct PairView {
  int index;
  std::size_t job_left, job_right;
};

// What CalibrateRecord's steps share: the inputs, the detection jobs and what each step leaves
// for the next.
struct CalibrationState {
  const TestRecord& record;
  const CalibrateOptions& o;
  const Rig& rig;
  CalibrationSummary run;
  std::map<std::string, CameraQuality> quality;
  std::vector<Job> jobs;
  std::map<std::string, std::vector<PairView>> pair_views;
  std::map<std::string, std::size_t> world_job;
  std::map<std::string, std::pair<cv::Size, fs::path>> sizes;
  std::vector<cv::Point3f> board_pts;
  // The stereo step's estimate of the world board view's pose per pair (with its covariance).
  std::map<std::string, Eigen::Isometry3d> world_view_pose;
};

std::string ViewName(const std::string& pair, int index) {
  return fmt::format("{}/{:03d}", pair, index);
}

// Step 1a: every image to detect: the stereo views of every pair (a view missing a camera's
// image is recorded and dropped), then the world views (one per camera, required).
void ListDetectionJobs(CalibrationState& s) {
  const Rig& rig = s.rig;
  for (const StereoPair& p : rig.pairs) {
    const std::string& l = rig.cameras[p.left].id;
    const std::string& r = rig.cameras[p.right].id;
    std::vector<fs::path> ignored;
    for (const StereoView& v : s.record.StereoViews(p.id, &ignored)) {
      const std::string name = ViewName(p.id, v.index);
      if (!v.missing.empty()) {
        const std::string msg = fmt::format("view {} dropped: no image of {} in {}", name,
                                            v.missing[0], Rel(s.record, s.record.stereo_dir(p.id)));
        log::Warn("{}", msg);
        s.run.warnings.push_back(msg);
        for (const auto& [cam, file] : v.images) {
          s.quality[cam].views.push_back(
              {name, Rel(s.record, file), ViewStatus::State::kMissing, "partner image missing"});
        }
        continue;
      }
      s.jobs.push_back({v.images.at(l), &rig.board, p.left});
      s.jobs.push_back({v.images.at(r), &rig.board, p.right});
      s.pair_views[p.id].push_back({v.index, s.jobs.size() - 2, s.jobs.size() - 1});
    }
    for (const fs::path& f : ignored) log::Debug("ignoring {}", f.string());
  }
  const auto world_files = s.record.WorldViews();
  for (const Camera& c : rig.cameras) {
    auto it = world_files.find(c.id);
    if (it == world_files.end()) {
      throw InputError(s.record.world_dir() / (c.id + ".png"), "",
                       "world board image of camera " + c.id + " is missing");
    }
    s.jobs.push_back({it->second, &rig.world_board});
    s.world_job[c.id] = s.jobs.size() - 1;
  }
}

// Step 1b: the detections; an unreadable image or a camera that cannot keep enough views is an
// InputError naming it.
void DetectBoards(CalibrationState& s, const ProgressCallback& progress) {
  const DetectionOutcome detected =
      RunDetections(s.jobs, s.o.detection, static_cast<int>(s.rig.cameras.size()),
                    s.o.intrinsics.min_views - 1, progress);  // - 1: the world view counts too
  for (const Job& j : s.jobs) {
    if (!j.error.empty()) throw InputError(j.file, "", j.error);
  }
  if (detected.failed_camera >= 0) {
    const Camera& c = s.rig.cameras[static_cast<std::size_t>(detected.failed_camera)];
    throw InputError(s.record.stereo_dir(c.pair), "",
                     fmt::format("camera {}: no {} found in {} of its {} stereo views, so fewer "
                                 "than the {} needed can remain; detection stopped early",
                                 c.id, ToString(s.rig.board.type), detected.failed, detected.views,
                                 s.o.intrinsics.min_views - 1));
  }
}

// Step 2: image sizes must agree within each camera (InputError naming both files).
void CheckImageSizes(CalibrationState& s) {
  auto check_size = [&](const std::string& cam, const Job& j) {
    if (!j.error.empty()) throw InputError(j.file, "", j.error);
    auto [it, inserted] = s.sizes.emplace(cam, std::make_pair(j.size, j.file));
    if (!inserted && it->second.first != j.size) {
      throw InputError(j.file, "",
                       fmt::format("image of camera {} is {}x{} but {} is {}x{}; all images of "
                                   "one camera must have the same size",
                                   cam, j.size.width, j.size.height, it->second.second.string(),
                                   it->second.first.width, it->second.first.height));
    }
  };
  for (const StereoPair& p : s.rig.pairs) {
    for (const PairView& v : s.pair_views[p.id]) {
      check_size(s.rig.cameras[p.left].id, s.jobs[v.job_left]);
      check_size(s.rig.cameras[p.right].id, s.jobs[v.job_right]);
    }
  }
  for (const auto& [cam, j] : s.world_job) check_size(cam, s.jobs[j]);
}

// A camera's views for its intrinsics: each stereo view's status recorded in its quality (the
// rejected ones warned about), the detected ones returned with their status index and job.
struct CameraViews {
  std::vector<ViewPoints> views;
  std::vector<std::size_t> status_index, view_job;
};

CameraViews StereoViewsOf(CalibrationState& s, const Camera& c,
                          const std::vector<std::pair<std::string, std::size_t>>& names) {
  CameraQuality& q = s.quality[c.id];
  CameraViews out;
  for (const auto& [name, j] : names) {
    const Job& job = s.jobs[j];
    q.views.push_back({name, Rel(s.record, job.file),
                       job.detection.ok ? ViewStatus::State::kUsed : ViewStatus::State::kRejected,
                       job.detection.message});
    if (job.detection.ok) {
      out.views.push_back({name, s.board_pts, job.detection.points});
      out.status_index.push_back(q.views.size() - 1);
      out.view_job.push_back(j);
    } else {
      s.run.warnings.push_back(
          fmt::format("{} view {} rejected: {}", c.id, name, job.detection.message));
    }
  }
  return out;
}

// The world view (the last of `views`) out of an intrinsics result's bookkeeping.
void RemoveWorldView(IntrinsicsResult& r, std::vector<ViewPoints>& views) {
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

// The intrinsics' kept and dropped views, their errors and corners, in the camera's quality.
void RecordIntrinsics(CalibrationState& s, const Camera& c, const IntrinsicsResult& r,
                      const CameraViews& v) {
  CameraQuality& q = s.quality[c.id];
  for (std::size_t k = 0; k < r.kept.size(); ++k) {
    q.views[v.status_index[r.kept[k]]].error_px = r.kept_error_px[k];
    const auto& pts = v.views[r.kept[k]].image;
    q.corners.insert(q.corners.end(), pts.begin(), pts.end());
    if (q.sample_image.empty())
      q.sample_image = s.record.root() / q.views[v.status_index[r.kept[k]]].file;
  }
  for (const auto& [index, err] : r.dropped) {
    ViewStatus& st = q.views[v.status_index[index]];
    st.state = ViewStatus::State::kDropped;
    st.error_px = err;
    st.reason = fmt::format("outlier: reprojection error {:.2f} px", err);
    s.run.warnings.push_back(
        fmt::format("{} view {} dropped as an outlier ({:.2f} px)", c.id, st.view, err));
  }
  q.views_used = static_cast<int>(r.kept.size());
  q.rms_px = r.rms_px;
  q.coverage = r.coverage;
  q.std_dev.assign(r.std_dev.begin<double>(), r.std_dev.end<double>());
}

// Step 3 for one camera: its intrinsics from all of its accepted views (the world board, a
// large oblique view of the same camera, among them; it goes last, so it is never dropped as
// an outlier by index), the circle centres corrected for perspective where asked.
void CalibrateCamera(CalibrationState& s, const Camera& c,
                     const std::vector<std::pair<std::string, std::size_t>>& names) {
  CameraViews v = StereoViewsOf(s, c, names);
  const Job& world = s.jobs[s.world_job.at(c.id)];
  const bool use_world = world.detection.ok;
  if (use_world) {
    v.views.push_back({"world", DetectedObjectPoints(world.detection, s.rig.world_board),
                       world.detection.points});
    v.view_job.push_back(s.world_job.at(c.id));
  }
  const cv::Size size = s.sizes.at(c.id).first;
  IntrinsicsResult r = CalibrateIntrinsics(v.views, size, s.o.intrinsics, c.id);
  if (s.o.circle_perspective_correction && CorrectCircleViews(&v.views, v.view_job, &s.jobs, r)) {
    r = CalibrateIntrinsics(v.views, size, s.o.intrinsics, c.id);
  }
  if (use_world) RemoveWorldView(r, v.views);  // the bookkeeping below: stereo views only
  RecordIntrinsics(s, c, r, v);
  CameraCalibration cal;
  cal.id = c.id;
  cal.image_size = size;
  cal.K = r.K;
  cal.dist = r.dist;
  cal.rms_px = r.rms_px;
  s.run.calibration.cameras.push_back(cal);
}

// Step 3: intrinsics per camera.
void CalibrateCameras(CalibrationState& s) {
  s.board_pts = BoardObjectPoints(s.rig.board);
  std::map<std::string, std::vector<std::pair<std::string, std::size_t>>> cam_views;
  for (const StereoPair& p : s.rig.pairs) {
    for (const PairView& v : s.pair_views[p.id]) {
      const std::string name = ViewName(p.id, v.index);
      cam_views[s.rig.cameras[p.left].id].emplace_back(name, v.job_left);
      cam_views[s.rig.cameras[p.right].id].emplace_back(name, v.job_right);
    }
  }
  for (const Camera& c : s.rig.cameras) CalibrateCamera(s, c, cam_views[c.id]);
}

// Step 4a: a pair's stereo views: those both cameras used (InputError below min_views), and
// the world board seen by both at once, one more large, oblique stereo view.
std::pair<std::vector<ViewPoints>, std::vector<ViewPoints>> PairStereoViews(CalibrationState& s,
                                                                            const StereoPair& p) {
  const std::string& l = s.rig.cameras[p.left].id;
  const std::string& r = s.rig.cameras[p.right].id;
  auto used = [&](const std::string& cam, const std::string& name) {
    for (const ViewStatus& st : s.quality[cam].views) {
      if (st.view == name) return st.state == ViewStatus::State::kUsed;
    }
    return false;
  };
  std::vector<ViewPoints> lv, rv;
  for (const PairView& v : s.pair_views[p.id]) {
    const std::string name = ViewName(p.id, v.index);
    if (!used(l, name) || !used(r, name)) continue;
    lv.push_back({name, s.board_pts, s.jobs[v.job_left].detection.points});
    rv.push_back({name, s.board_pts, s.jobs[v.job_right].detection.points});
  }
  if (static_cast<int>(lv.size()) < s.o.intrinsics.min_views) {
    throw InputError(s.record.stereo_dir(p.id), "",
                     fmt::format("pair {} has only {} usable stereo views ({} and {} both "
                                 "detected and not outliers), need at least {}",
                                 p.id, lv.size(), l, r, s.o.intrinsics.min_views));
  }
  const Detection& wl = s.jobs[s.world_job.at(l)].detection;
  const Detection& wr = s.jobs[s.world_job.at(r)].detection;
  if (wl.ok && wr.ok) {
    Detection dl = wl, dr = wr;
    KeepCommonPoints(&dl, &dr);  // a dual board may show one pattern to one camera only
    if (dl.points.size() >= 4) {
      const auto world_obj = DetectedObjectPoints(dl, s.rig.world_board);
      lv.push_back({"world", world_obj, dl.points});
      rv.push_back({"world", world_obj, dr.points});
    }
  }
  return {lv, rv};
}

// A pair's calibration from its stereo result, its covariance where the step has one (and the
// world view's pose it was estimated with).
PairCalibration PairCalibrationOf(CalibrationState& s, const StereoPair& p, const StereoResult& r) {
  PairCalibration pc;
  pc.id = p.id;
  pc.left = s.rig.cameras[p.left].id;
  pc.right = s.rig.cameras[p.right].id;
  pc.T_right_left = r.T_right_left;
  pc.rms_px = r.rms_px;
  pc.baseline_mm = r.baseline_mm;
  pc.R1 = r.R1;
  pc.R2 = r.R2;
  pc.P1 = r.P1;
  pc.P2 = r.P2;
  pc.Q = r.Q;
  if (r.covariance.ok) {
    cv::eigen2cv(r.covariance.covariance, pc.covariance);
    pc.corner_sigma_px = r.covariance.corner_sigma_px;
    if (r.covariance.gauge_covariance.size() > 0) {
      cv::eigen2cv(r.covariance.gauge_covariance, pc.world_covariance);
      s.world_view_pose[p.id] = PoseFromAngleAxis(r.covariance.gauge_pose).inverse();
    }
  } else {
    s.run.warnings.push_back("pair " + p.id + ": no calibration covariance (" +
                             r.covariance.message + ")");
  }
  return pc;
}

// Step 4: stereo per pair, on views used by both cameras; the intrinsics the stereo step
// refined are kept (consistent with R, T and the rectification).
void CalibratePairs(CalibrationState& s) {
  for (const StereoPair& p : s.rig.pairs) {
    const auto [lv, rv] = PairStereoViews(s, p);
    CameraCalibration& cl = *s.run.calibration.Camera(s.rig.cameras[p.left].id);
    CameraCalibration& cr = *s.run.calibration.Camera(s.rig.cameras[p.right].id);
    const StereoResult r =
        CalibrateStereo(lv, rv, cl.K, cl.dist, cr.K, cr.dist, cl.image_size, s.o.intrinsics, p.id);
    cl.K = r.K1;
    cl.dist = r.D1;
    cr.K = r.K2;
    cr.dist = r.D2;
    PairQuality pq;
    pq.id = p.id;
    pq.views_used = static_cast<int>(r.kept.size());
    for (const auto& [index, err] : r.dropped) {
      pq.dropped.push_back(lv[index].name);
      s.run.warnings.push_back(fmt::format(
          "pair {} view {} dropped as a stereo outlier ({:.2f} px)", p.id, lv[index].name, err));
    }
    pq.rms_px = r.rms_px;
    pq.baseline_mm = r.baseline_mm;
    pq.epipolar_rms_px = r.epipolar_rms_px;
    pq.epipolar_max_px = r.epipolar_max_px;
    s.run.calibration.pairs.push_back(PairCalibrationOf(s, p, r));
    s.run.pairs.push_back(pq);
  }
}

// Step 5a: each camera's world board points of a pair (for PnP) and the points both found
// (for triangulation); InputError naming the image when a camera has no board or they share
// fewer than 4 points.
void WorldViewsOfPair(const CalibrationState& s, const PairCalibration& pc, ViewPoints wv[2],
                      Detection common[2]) {
  for (int side = 0; side < 2; ++side) {
    const std::string& cam = side == 0 ? pc.left : pc.right;
    const Job& j = s.jobs[s.world_job.at(cam)];
    if (!j.detection.ok) {
      throw InputError(
          j.file, "",
          "no world board found in the image of camera " + cam + " (" + j.detection.message + ")");
    }
    wv[side] = {"world", DetectedObjectPoints(j.detection, s.rig.world_board), j.detection.points};
    common[side] = j.detection;
  }
  KeepCommonPoints(&common[0], &common[1]);
  if (common[0].points.size() < 4) {
    throw InputError(s.jobs[s.world_job.at(pc.left)].file, "",
                     fmt::format("pair {}: cameras {} and {} see no common part of the world "
                                 "board ({} points in common, need 4)",
                                 pc.id, pc.left, pc.right, common[0].points.size()));
  }
}

// What a pair's covariance means for the right projection of a point at the depth of the world
// origin (the specimen's base) over a 6 x 4 grid of the left image.
void ProjectionSigmas(const PairCalibration& pc, const CameraCalibration& cl,
                      const CameraCalibration& cr, PairQuality& pq) {
  if (pc.covariance.empty()) return;
  Eigen::MatrixXd cov;
  cv::cv2eigen(pc.covariance, cov);
  pq.corner_sigma_px = pc.corner_sigma_px;
  pq.uncertainty_depth_mm = (cl.T_world_cam.inverse() * Eigen::Vector3d::Zero()).z();
  pq.projection_sigma =
      ProjectionUncertainty(PairParameters(cl.K, cl.dist, cr.K, cr.dist, pc.T_right_left), cov,
                            cl.image_size, pq.uncertainty_depth_mm, 6, 4);
}

// Step 5 for one pair: the stereo step's estimate of the world view's pose where it was kept
// (the one its covariance describes, docs/calibration.md), else triangulation and a rigid fit,
// gives T_world_cam so that the pair's poses stay consistent with its stereo calibration; each
// camera's PnP pose is compared with it.
void LocatePairInWorld(CalibrationState& s, std::size_t pi) {
  PairCalibration& pc = s.run.calibration.pairs[pi];
  PairQuality& pq = s.run.pairs[pi];
  ViewPoints wv[2];
  Detection common[2];
  WorldViewsOfPair(s, pc, wv, common);
  CameraCalibration& cl = *s.run.calibration.Camera(pc.left);
  CameraCalibration& cr = *s.run.calibration.Camera(pc.right);
  const auto joint = s.world_view_pose.find(pc.id);
  const PairWorld w = PairWorldFromBoard(
      {"world", DetectedObjectPoints(common[0], s.rig.world_board), common[0].points},
      {"world", DetectedObjectPoints(common[1], s.rig.world_board), common[1].points}, cl.K,
      cl.dist, cr.K, cr.dist, pc.T_right_left,
      joint == s.world_view_pose.end() ? std::nullopt
                                       : std::optional<Eigen::Isometry3d>(joint->second));
  pq.world_residual_rms_mm = w.residual_rms_mm;
  pq.world_residual_max_mm = w.residual_max_mm;
  cl.T_world_cam = w.T_world_left;
  cr.T_world_cam = w.T_world_left * pc.T_right_left.inverse();
  ProjectionSigmas(pc, cl, cr, pq);
  for (int side = 0; side < 2; ++side) {
    CameraCalibration& cc = side == 0 ? cl : cr;
    CameraQuality& q = s.quality[cc.id];
    const BoardPose pnp = PoseFromBoard(wv[side], cc.K, cc.dist);
    q.world_pnp_rms_px = pnp.rms_px;
    const PoseDelta d = PoseDifference(pnp.T_world_cam, cc.T_world_cam);
    q.world_pnp_vs_stereo_mm = d.millimetres;
    q.world_pnp_vs_stereo_deg = d.degrees;
    q.views.push_back({"world", Rel(s.record, s.jobs[s.world_job.at(cc.id)].file),
                       ViewStatus::State::kUsed, "", pnp.rms_px});
  }
}

// Step 6 for one camera: its verdict from its RMS, coverage, views and world pose agreement.
Verdict GradeCamera(CameraQuality& q, const QualityThresholds& t) {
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
  return v;
}

// Step 6: verdicts per camera and pair, the run's the worst of them.
void GradeCalibration(CalibrationState& s) {
  const QualityThresholds& t = s.o.thresholds;
  for (const Camera& c : s.rig.cameras) {
    CameraQuality& q = s.quality[c.id];
    q.verdict = GradeCamera(q, t);
    s.run.verdict = Worst(s.run.verdict, q.verdict);
    s.run.cameras.push_back(q);
    if (q.world_pnp_vs_stereo_mm > t.world_agreement_good_mm ||
        q.world_pnp_vs_stereo_deg > t.world_agreement_good_deg) {
      s.run.warnings.push_back(
          fmt::format("{}: world pose from PnP and from the pair's triangulation disagree by "
                      "{:.2f} mm, {:.3f} deg",
                      c.id, q.world_pnp_vs_stereo_mm, q.world_pnp_vs_stereo_deg));
    }
  }
  for (PairQuality& pq : s.run.pairs) {
    Verdict v = Grade(pq.rms_px, t.stereo_rms_good_px, t.stereo_rms_marginal_px, "stereo RMS (px)",
                      &pq.notes);
    v = Worst(v, Grade(pq.epipolar_rms_px, t.epipolar_good_px, t.epipolar_marginal_px,
                       "epipolar error (px)", &pq.notes));
    v = Worst(v, Grade(pq.world_residual_rms_mm, t.world_residual_good_mm,
                       t.world_residual_marginal_mm, "world residual (mm)", &pq.notes));
    pq.verdict = v;
    s.run.verdict = Worst(s.run.verdict, v);
  }
}

}  // namespace

CalibrationSummary CalibrateRecord(const TestRecord& record, const CalibrateOptions& o,
                                   const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  CalibrationState s{record, o, record.rig()};
  for (const Camera& c : s.rig.cameras) s.quality[c.id].id = c.id;
  ListDetectionJobs(s);
  DetectBoards(s, progress);
  CheckImageSizes(s);
  CalibrateCameras(s);
  CalibratePairs(s);
  for (std::size_t pi = 0; pi < s.rig.pairs.size(); ++pi) LocatePairInWorld(s, pi);
  GradeCalibration(s);
  s.run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(s.run);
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
