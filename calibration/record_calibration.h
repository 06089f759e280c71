// Calibrating a test record: detect the boards in calibration/ (in parallel), calibrate every
// camera and pair, fix the world frame, judge the quality, and write the results
// (results/calibration.yaml, the store, results/calibration/report.html).
#pragma once

#include <string>
#include <vector>

#include "calibration/board_detection.h"
#include "calibration/calibration.h"
#include "calibration/calibration_covariance.h"
#include "calibration/calibration_store.h"
#include "calibration/geometric_calibration.h"
#include "calibration/verdict.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/progress.h"

namespace tubescope {

// Verdict thresholds (documented in docs/calibration.md).
struct QualityThresholds {
  double camera_rms_good_px = 0.5, camera_rms_marginal_px = 1.0;
  double coverage_good = 0.5, coverage_marginal = 0.3;
  int views_good = 10;  // fewer (but >= min_views) is marginal
  double stereo_rms_good_px = 0.5, stereo_rms_marginal_px = 1.0;
  double epipolar_good_px = 0.3, epipolar_marginal_px = 0.8;
  double world_residual_good_mm = 0.5, world_residual_marginal_mm = 1.5;
  double world_agreement_good_mm = 1.0, world_agreement_marginal_mm = 3.0;
  double world_agreement_good_deg = 0.1, world_agreement_marginal_deg = 0.3;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("camera_rms_good_px", s.camera_rms_good_px);
    v("camera_rms_marginal_px", s.camera_rms_marginal_px);
    v("coverage_good", s.coverage_good);
    v("coverage_marginal", s.coverage_marginal);
    v("views_good", s.views_good);
    v("stereo_rms_good_px", s.stereo_rms_good_px);
    v("stereo_rms_marginal_px", s.stereo_rms_marginal_px);
    v("epipolar_good_px", s.epipolar_good_px);
    v("epipolar_marginal_px", s.epipolar_marginal_px);
    v("world_residual_good_mm", s.world_residual_good_mm);
    v("world_residual_marginal_mm", s.world_residual_marginal_mm);
    v("world_agreement_good_mm", s.world_agreement_good_mm);
    v("world_agreement_marginal_mm", s.world_agreement_marginal_mm);
    v("world_agreement_good_deg", s.world_agreement_good_deg);
    v("world_agreement_marginal_deg", s.world_agreement_marginal_deg);
  }
  void Check() const;  // each good threshold within its marginal one
};

struct CalibrateOptions {
  DetectionOptions detection;
  IntrinsicsOptions intrinsics;
  QualityThresholds thresholds;
  // Circle boards whose rig.yaml gives circle_diameter_mm: detected centres corrected for
  // perspective after a first calibration of each camera, which is then redone.
  bool circle_perspective_correction = true;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("detection", s.detection);
    v("intrinsics", s.intrinsics);
    v("thresholds", s.thresholds);
    v("circle_perspective_correction", s.circle_perspective_correction);
  }
  void Check() const;
};

struct ViewStatus {
  std::string view;  // "A/007" or "world"
  std::string file;  // image file (relative to the record)
  enum class State { kUsed, kRejected, kDropped, kMissing } state = State::kUsed;
  std::string reason;
  double error_px = 0.;  // reprojection RMS when used or dropped
};
std::string ToString(ViewStatus::State s);

struct CameraQuality {
  std::string id;
  std::vector<ViewStatus> views;
  int views_used = 0;
  double rms_px = 0., coverage = 0.;
  std::vector<double> std_dev;  // fx, fy, cx, cy, k1, k2, p1, p2, k3
  double world_pnp_rms_px = 0.;
  double world_pnp_vs_stereo_mm = 0., world_pnp_vs_stereo_deg = 0.;
  Verdict verdict = Verdict::kGood;
  std::vector<std::string> notes;  // why not good
  // For the report's coverage picture: every corner used, and one of the camera's images.
  std::vector<cv::Point2f> corners;
  std::filesystem::path sample_image;
};

struct PairQuality {
  std::string id;
  int views_used = 0;
  std::vector<std::string> dropped;  // stereo outlier views
  double rms_px = 0., baseline_mm = 0.;
  double epipolar_rms_px = 0., epipolar_max_px = 0.;
  double world_residual_rms_mm = 0., world_residual_max_mm = 0.;
  // The corner noise the stereo residuals imply, and what the calibration's
  // covariance means for the right projection of a point at the depth of the world origin (the
  // specimen's base) over a 6 x 4 grid of the left image (empty without a covariance).
  double corner_sigma_px = 0.;
  double uncertainty_depth_mm = 0.;
  std::vector<ProjectionSigma> projection_sigma;
  Verdict verdict = Verdict::kGood;
  std::vector<std::string> notes;
};

struct CalibrationSummary {
  Calibration calibration;
  std::vector<CameraQuality> cameras;
  std::vector<PairQuality> pairs;
  Verdict verdict = Verdict::kGood;
  std::vector<std::string> warnings;  // dropped views, disagreements
  double seconds = 0.;
};

// Throws InputError/Error naming the files for the fatal cases (too few views, no board in a
// world image, images of different sizes in one camera).
CalibrationSummary CalibrateRecord(const TestRecord& record, const CalibrateOptions& options = {},
                                   const ProgressCallback& progress = {});

// results/calibration.yaml, results/calibration/report.html (+ images) and a row in the
// database (calibrations, with the yaml's checksum) with inputs and quality. Returns the
// calibration's id.
std::int64_t WriteCalibration(const TestRecord& record, const CalibrationSummary& run,
                              const CalibrateOptions& options, Database& db, std::int64_t run_id);

std::string QualityJson(const CalibrationSummary& run);

}  // namespace tubescope
