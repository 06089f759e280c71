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
  cv::Mat R, T;  // X_right = R X_left + T (mm)
  double rms_px = 0.;
  double baseline_mm = 0.;
  // Rectification (cv::stereoRectify, CALIB_ZERO_DISPARITY): R1, R2 3x3; P1, P2 3x4; Q 4x4.
  cv::Mat R1, R2, P1, P2, Q;
};

struct Calibration {
  std::vector<CameraCalibration> cameras;
  std::vector<PairCalibration> pairs;

  const CameraCalibration* Camera(const std::string& id) const;
  CameraCalibration* Camera(const std::string& id);
  const PairCalibration* Pair(const std::string& id) const;

  void Save(const std::filesystem::path& file) const;
  // Throws InputError naming the file and key when something is missing or malformed.
  static Calibration Load(const std::filesystem::path& file);
};

}  // namespace tubescope
