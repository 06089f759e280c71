// Sub-pixel matching of subsets between two unrectified images along the epipolar curve
// (the raw-image variant): inverse-compositional Gauss-Newton on the zero-normalized
// SSD with the rectified matcher's shape function (dic_refine.h: affine along the epipolar
// direction, one offset across it), acting in each camera's *locally* rectified frame: the
// pair's rectification linearized at the match (`EpipolarFrame`, from the rectify maps). The
// left subset is read at the left camera's own pixels (no interpolation at all), the right
// camera's raw image is a cubic B-spline (prefiltered once); neither image is resampled into
// a rectified one first.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "analysis/stereo/bspline_image.h"
#include "analysis/stereo/dic_refine.h"

namespace tubescope {

// The pair's rectification, linearized at one match.
struct EpipolarFrame {
  Eigen::Matrix2d left = Eigen::Matrix2d::Identity();   // left raw px per left rectified px
  Eigen::Matrix2d right = Eigen::Matrix2d::Identity();  // right raw px per right rectified px
};

struct EpipolarMatch {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // where the left pixel lands, right raw image
  // The affine map of the subset's raw offsets into the right raw image (for the next match's
  // start) and the rectified shape (x' = x + ux dx + uy dy along the epipolar line).
  Eigen::Matrix2d shape = Eigen::Matrix2d::Identity();
  double ux = 0., uy = 0.;
  double zncc = 0.;
  int iterations = 0;
  bool ok = false;       // and zncc >= min_zncc, within max_update_px of the start
  double sigma_px = 0.;  // matching standard deviation of the disparity (rectified px)
  // How the disparity answers its second derivatives over the left raw pixels (the grid's):
  // it returns d + curv_xx d_xx + curv_xy d_xy + curv_yy d_yy (DicMatch::curv_*).
  double curv_xx = 0., curv_xy = 0., curv_yy = 0.;
};

class EpipolarDicMatcher {
 public:
  // One-channel images, each a window of its camera's image whose top-left pixel is at
  // `left_origin` / `right_origin` of that image: pixels are given and returned in the
  // cameras' coordinates. Prefilters the right window and estimates the noise from both.
  EpipolarDicMatcher(const cv::Mat& left, cv::Point left_origin, const cv::Mat& right,
                     cv::Point right_origin, const DicOptions& options);
  // The subset around left pixel (x, y), from `start` in the right image with the rectified
  // shape (ux, uy) zero or that of `shape`, in the pair's rectification at the match `frame`.
  EpipolarMatch Refine(int x, int y, const Eigen::Vector2d& start,
                       const EpipolarFrame& frame) const;
  EpipolarMatch Refine(int x, int y, const Eigen::Vector2d& start, const EpipolarFrame& frame,
                       const EpipolarMatch& shape) const;
  double noise_sigma() const { return noise_; }  // Immerkaer's, grey levels

 private:
  EpipolarMatch RefineShaped(int x, int y, const Eigen::Vector2d& start, const EpipolarFrame& frame,
                             const EpipolarMatch* shape) const;
  cv::Mat left_, left_gx_, left_gy_;  // CV_64F
  BsplineImage right_;
  cv::Point left_origin_, right_origin_;
  DicOptions options_;
  double noise_ = 0.;
};

}  // namespace tubescope
