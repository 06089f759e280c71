// Internal to analysis (only its .cc files include it): what the DIC matchers of
// stereo_reconstruction.cc share once a grid of left pixels is refined: the grid's wrong
// matches, the affine subset's curvature bias, and the move from rectified pixels and
// disparities to world points.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <cstddef>

#include "calibration/calibration.h"

namespace tubescope::internal {

// Reprojection (Q) and the move to the world frame folded per row: with w = q32 d + q33,
// p = (a_row + ex x) / w + t, where a_row = R (offset.x + q03, y + offset.y + q13, q23),
// ex = R e_x. Pixels (x, y) are rectified left pixels relative to `offset`; any real x, y.
class RectifiedToWorld {
 public:
  RectifiedToWorld(const CameraCalibration& left, const PairCalibration& pair, cv::Point offset);
  Eigen::Vector3d Row(double y) const {
    return R_ * Eigen::Vector3d(offset_.x + q03_, y + offset_.y + q13_, q23_);
  }
  // The world point of pixel (x, y) with disparity d and the row term `a` = Row(y).
  bool Point(const Eigen::Vector3d& a, double x, double d, Eigen::Vector3d* p) const {
    const double w = q32_ * d + q33_;
    if (std::abs(w) < 1e-12) return false;
    *p = (a + ex_ * x) / w + t_;
    return true;
  }

 private:
  cv::Point offset_;
  double q03_, q13_, q23_, q32_, q33_;
  Eigen::Matrix3d R_;
  Eigen::Vector3d t_, ex_;
};

// Per grid cell the subset's response to the disparity's second derivatives along the grid's
// axes (px per px^-2; DicMatch::curv_*).
struct CurvatureResponse {
  cv::Mat xx, xy, yy;  // CV_32F, the grid's size
};

// The affine shape function's bias to subtract per cell of a refined disparity grid (CV_32F,
// NaN where not refined; cells `step` px apart, subsets of radius `radius`). `c` null: every
// subset's response the uniform r (r + 1) / 6 and d_xy left out (curvature_response
// "uniform").
cv::Mat CurvatureBias(const cv::Mat& grid, const CurvatureResponse* c, int step, int radius);

// A refined disparity farther than max_px from what its grid neighbours predict is set to NaN
// (a wrong match); so is a cell without one pair of opposite neighbours. Returns how many.
std::size_t RemoveGridOutliers(cv::Mat& grid, double max_px);

}  // namespace tubescope::internal
