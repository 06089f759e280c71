// The calibration steps on detected points: intrinsics per camera with outlier views
// dropped, stereo per pair with rectification and epipolar error, and the world frame from
// the world board (PnP per camera, and per pair the least-squares rigid transform between
// triangulated corners and board coordinates: Umeyama/Kabsch, paper 002 eq. 9).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration_covariance.h"
#include "core/util/options.h"

namespace tubescope {

struct ViewPoints {
  std::string name;  // e.g. "A/007"
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
};

struct IntrinsicsOptions {
  int flags = 0;                   // cv::calibrateCamera flags (0: k1, k2, p1, p2, k3 free)
  double outlier_factor = 3.0;     // a view is an outlier above factor x median error ...
  double outlier_floor_px = 0.25;  // ... and above median + this
  int max_rounds = 3;              // drop-and-redo rounds
  int min_views = 6;
  int coverage_cols = 8, coverage_rows = 6;  // grid for the coverage fraction
  // Stereo: refine both cameras' intrinsics jointly with the pair's geometry (each board pose
  // is then seen by two cameras at once); false keeps the per-camera intrinsics fixed.
  bool stereo_refines_intrinsics = true;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("flags", s.flags);
    v("outlier_factor", s.outlier_factor);
    v("outlier_floor_px", s.outlier_floor_px);
    v("max_rounds", s.max_rounds);
    v("min_views", s.min_views);
    v("coverage_cols", s.coverage_cols);
    v("coverage_rows", s.coverage_rows);
    v("stereo_refines_intrinsics", s.stereo_refines_intrinsics);
  }
  void Check() const;
};

struct IntrinsicsResult {
  cv::Mat K, dist;
  double rms_px = 0.;
  std::vector<int> kept;                        // indices of the views used
  std::vector<double> kept_error_px;            // their RMS errors
  std::vector<std::pair<int, double>> dropped;  // outlier views: index, RMS error when dropped
  cv::Mat std_dev;                              // fx, fy, cx, cy, k1, k2, p1, p2, k3
  double coverage = 0.;                         // fraction of grid cells with a corner
};

// Throws Error if fewer than min_views remain.
IntrinsicsResult CalibrateIntrinsics(const std::vector<ViewPoints>& views, cv::Size image_size,
                                     const IntrinsicsOptions& options, const std::string& camera);

double CornerCoverage(const std::vector<ViewPoints>& views, cv::Size image_size, int cols,
                      int rows);

struct StereoResult {
  cv::Mat K1, D1, K2, D2;  // intrinsics after the stereo step (refined or as given)
  Eigen::Isometry3d T_right_left = Eigen::Isometry3d::Identity();  // p_right = T * p_left
  double rms_px = 0.;
  double baseline_mm = 0.;
  std::vector<int> kept;
  std::vector<double> kept_error_px;
  std::vector<std::pair<int, double>> dropped;
  cv::Mat R1, R2, P1, P2, Q;
  double epipolar_rms_px = 0., epipolar_max_px = 0.;  // |y_left - y_right| of rectified corners
  PairCovariance covariance;                          // of K1 D1 K2 D2 R T
};

// `left` and `right` views are paired by index (same object points). Intrinsics are fixed.
StereoResult CalibrateStereo(const std::vector<ViewPoints>& left,
                             const std::vector<ViewPoints>& right, const cv::Mat& K1,
                             const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2,
                             cv::Size image_size, const IntrinsicsOptions& options,
                             const std::string& pair);

struct BoardPose {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  // board frame = world
  double rms_px = 0.;
};
BoardPose PoseFromBoard(const ViewPoints& view, const cv::Mat& K, const cv::Mat& D);

struct PairWorld {
  Eigen::Isometry3d T_world_left = Eigen::Isometry3d::Identity();
  double residual_rms_mm = 0., residual_max_mm = 0.;
};
// Triangulates the board points with the pair's stereo calibration and fits the rigid
// transform from the left camera frame to the board (world) frame; with `given`, takes that
// transform instead (the stereo step's own estimate of the world board view's pose) and
// reports its residuals.
PairWorld PairWorldFromBoard(const ViewPoints& left, const ViewPoints& right, const cv::Mat& K1,
                             const cv::Mat& D1, const cv::Mat& K2, const cv::Mat& D2,
                             const Eigen::Isometry3d& T_right_left,
                             const std::optional<Eigen::Isometry3d>& given = std::nullopt);

}  // namespace tubescope
