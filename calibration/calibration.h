// The rig's calibration: intrinsics and pose of every camera, stereo geometry and
// rectification of every pair. Read and written as results/calibration.yaml with the keys of
// spec/test-record.md (plus rectification keys, docs/calibration.md).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace tubescope {

// Largest image side accepted (px): larger values in a file are an error, not an allocation.
inline constexpr int kMaxImageSide = 65536;

// Shapes and types below are checked by Load (and Validate): a file that does not match is
// an InputError naming the file and key.
struct CameraCalibration {
  std::string id;
  cv::Size image_size;
  cv::Mat K;     // 3x3 CV_64F
  cv::Mat dist;  // 1x5 CV_64F (k1, k2, p1, p2, k3)
  double rms_px = 0.;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
};

struct PairCalibration {
  std::string id, left, right;
  // p_right = T_right_left * p_left (mm); calibration.yaml keeps it as the spec's R (3x3) and
  // T (3x1), OpenCV's X_right = R X_left + T.
  Eigen::Isometry3d T_right_left = Eigen::Isometry3d::Identity();
  double rms_px = 0.;
  double baseline_mm = 0.;
  // Rectification (cv::stereoRectify, CALIB_ZERO_DISPARITY): R1, R2 3x3; P1, P2 3x4; Q 4x4,
  // all CV_64F (empty when the file has none).
  cv::Mat R1, R2, P1, P2, Q;
  // Optional keys `covariance`, `corner_sigma_px`: the covariance (24 x 24 CV_64F)
  // of left fx fy cx cy k1 k2 p1 p2 k3, right the same, R as an angle-axis vector (rad), T (mm)
  // (calibration_covariance.h), and the corner noise the calibration's residuals imply; empty
  // and 0 when the file has none.
  cv::Mat covariance;
  double corner_sigma_px = 0.;
  // Optional key `world_covariance` (30 x 30 CV_64F): the 24 parameters above jointly with the
  // world board view's pose in the left camera (angle-axis rad, translation mm), whose noise
  // moves the cameras and the world frame together (calibration_covariance.h). Empty when the
  // file has none (older calibrations: the world frame's noise is then drawn from the corners).
  cv::Mat world_covariance;
};

// OpenCV's rotation matrix (3x3) and translation vector (3x1), CV_64F, of a rigid motion, for
// the OpenCV calls that need them, and back.
cv::Mat RotationCv(const Eigen::Isometry3d& T);
cv::Mat TranslationCv(const Eigen::Isometry3d& T);
Eigen::Isometry3d IsometryFromCv(const cv::Mat& R, const cv::Mat& t);

struct Calibration {
  std::vector<CameraCalibration> cameras;
  std::vector<PairCalibration> pairs;

  const CameraCalibration* Camera(const std::string& id) const;
  CameraCalibration* Camera(const std::string& id);
  const PairCalibration* Pair(const std::string& id) const;

  void Save(const std::filesystem::path& file) const;
  // Throws InputError naming the file and key when something is missing or malformed: matrix
  // shapes and types, finite values, rigid poses, image sizes, pairs naming known cameras.
  static Calibration Load(const std::filesystem::path& file);
  // The same checks on a calibration in memory (`file` names it in the messages).
  void Validate(const std::filesystem::path& file) const;
};

}  // namespace tubescope
