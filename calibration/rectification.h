// A stereo pair's rectification: both cameras turned to a common orientation with parallel
// rows, one pinhole projection for both (CALIB_ZERO_DISPARITY).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace tubescope {

// cv::stereoRectify's R1, R2 (3x3), P1, P2 (3x4), Q (4x4), all CV_64F.
struct Rectification {
  cv::Mat R1, R2, P1, P2, Q;
};

// The largest zoom of the rectified images over the cameras' own focal length that is kept.
inline constexpr double kMaxRectifiedZoom = 1.3;

// OpenCV's rectification keeping valid pixels only (alpha 0). Where a strongly distorted lens
// makes OpenCV's valid region collapse, its zoom explodes (×9.3 on a drawn rig with k1 −0.17,
// k3 −0.08) and the specimen falls outside the rectified images: beyond kMaxRectifiedZoom the
// projection is replaced by the cameras' mean focal length, centred where the two images'
// centres' rays fall (the rotations R1, R2 are OpenCV's either way). p_right = T_right_left
// p_left (mm).
Rectification RectifyPair(const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2,
                          const cv::Mat& D2, cv::Size size, const Eigen::Isometry3d& T_right_left);

}  // namespace tubescope
