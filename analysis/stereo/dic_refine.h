// Sub-pixel refinement of stereo correspondences by digital image correlation (first
// part): each point of the rectified left image is matched in the rectified right image by
// inverse-compositional Gauss-Newton (IC-GN) on the zero-normalized sum of squared differences
// (ZNSSD), with a first-order shape function for rectified pairs (rows stay rows: an affine
// horizontal warp and one vertical offset per subset, the epipolar constraint of a rectified
// pair), the right image interpolated as a cubic B-spline (prefiltered once). The start is the
// coarse disparity (e.g. SGBM's). Per point: the disparity, the vertical offset, ZNCC, iterations,
// convergence, and the matching sigma from the image noise and the subset's gradients (sigma_u^2 =
// 2 sigma_n^2 (H^-1)_uu, the DIC formula 2 sigma_n^2 / sum g_x^2 for a pure translation).
#pragma once

#include <opencv2/core/mat.hpp>

#include "analysis/stereo/bspline_image.h"
#include "core/util/options.h"

namespace tubescope {

struct DicOptions {
  int subset_radius = 10;  // subset (2r + 1)^2 pixels (speckle: 7 converges slowly)
  // 1: the horizontal displacement affine over the subset; 2: also its three second-order
  // terms (dx^2, dx dy, dy^2), so a curved surface's disparity is matched without the affine
  // subset's bias (d_xx + d_yy)/2 r(r+1)/3, at the cost of a noisier centre value.
  int shape_order = 1;
  int max_iterations = 20;
  double tolerance = 1e-3;    // stop when the update moves the subset's corners less (px)
  double min_zncc = 0.8;      // below: not a match
  double max_update_px = 2.;  // a refined disparity farther from the start: not converged
  // RefineFromMap: a subset in which two neighbouring coarse disparities differ by more (a
  // depth edge inside it, where a square subset straddles two surfaces) is not refined;
  // slanted surfaces pass (the affine shape function follows them).
  double max_neighbour_jump_px = 0.5;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("subset_radius", s.subset_radius);
    v("shape_order", s.shape_order);
    v("max_iterations", s.max_iterations);
    v("tolerance", s.tolerance);
    v("min_zncc", s.min_zncc);
    v("max_update_px", s.max_update_px);
    v("max_neighbour_jump_px", s.max_neighbour_jump_px);
  }
  void Check() const;  // throws OptionError naming the field
};

struct DicMatch {
  double disparity = 0.;  // x_left - x_right at the subset centre
  double dy = 0.;         // y_right - y_left (0 for a perfect rectification)
  double zncc = 0.;
  int iterations = 0;
  bool ok = false;             // and zncc >= min_zncc, within max_update_px of the start
  double sigma_px = 0.;        // matching standard deviation of the disparity
  bool on_one_surface = true;  // RefineFromMap: the subset did not straddle a depth edge
  // The shape of the warp: x' = x + dx - disparity + ux dx + uy dy + uxx dx^2 / 2 + uxy dx dy +
  // uyy dy^2 / 2, y' = y + dy + dy_offset (left subset offsets dx, dy; the second-order terms
  // stay 0 with shape_order 1).
  double ux = 0., uy = 0., uxx = 0., uxy = 0., uyy = 0.;
  // shape_order 1: how the disparity answers the true disparity field's second derivatives
  // (px per px^-2): an affine subset returns d + curv_xx d_xx + curv_xy d_xy + curv_yy d_yy at
  // its centre. From the subset's own gradients (the Gauss-Newton projection of the quadratic
  // terms onto the affine shape), not the uniform r (r + 1) / 6: a subset whose texture is
  // foreshortened or blurred unevenly weighs its pixels unevenly. 0 with shape_order 2.
  double curv_xx = 0., curv_xy = 0., curv_yy = 0.;
};

// Whether the subset of radius r around (x, y) of a coarse disparity map (CV_32F; <= 0 or NaN:
// invalid) lies on one surface: every coarse disparity in it valid, no jump above `jump_px`
// between neighbours (a depth edge inside the subset). False also where it leaves the map.
bool CoarseSubsetOnOneSurface(const cv::Mat& coarse, int x, int y, int r, double jump_px);

class DicMatcher {
 public:
  // Rectified images, one channel each, the same size. Prefilters the right one (~0.1 s for
  // 1600 x 1200) and estimates the noise from both.
  // `right_x0`: the right image may be a column range of the left image's frame, starting at
  // this column (the same rows); disparities stay in the left image's frame.
  DicMatcher(const cv::Mat& left, const cv::Mat& right, const DicOptions& options = {},
             int right_x0 = 0);
  // The left pixel (x, y) (integers: subset centres are pixels) from disparity d0, the start's
  // shape zero or that of `shape` (its vertical offset and affine terms). Matches whose shape
  // leaves |ux| <= 0.9, |uy| <= 1 (beyond: folded or grazing) count as diverged (!ok).
  DicMatch Refine(int x, int y, double d0) const;
  DicMatch Refine(int x, int y, double d0, const DicMatch& shape) const;
  // As Refine, starting from a coarse disparity map (CV_32F, px; <= 0 or NaN: invalid) at
  // (x, y), where the subset lies on one surface: every coarse disparity within it valid and
  // no jump between neighbours above max_neighbour_jump_px. Elsewhere on_one_surface is false,
  // nothing is refined (ok false) and the caller keeps the coarse value.
  DicMatch RefineFromMap(int x, int y, const cv::Mat& coarse) const;
  // The same, `neighbour` a match of the same row `neighbour_dx` px to the left: when ok, its
  // affine terms predict the start (closer than the coarse map's: fewer iterations) where the
  // prediction lies within 1 px of the coarse disparity.
  DicMatch RefineFromMap(int x, int y, const cv::Mat& coarse, const DicMatch& neighbour,
                         int neighbour_dx) const;
  double noise_sigma() const { return noise_; }

 private:
  template <int N>
  DicMatch RefineWith(int x, int y, double d0, const DicMatch* shape) const;  // shape: or null
  DicMatch RefineShaped(int x, int y, double d0, const DicMatch* shape) const;
  DicMatch RefineFromMapWith(int x, int y, const cv::Mat& coarse, const DicMatch* neighbour,
                             int neighbour_dx) const;

  cv::Mat left_, left_gx_, left_gy_;  // CV_32F: the reference image and its gradients
  BsplineImage right_;
  DicOptions options_;
  double noise_ = 0.;
  int right_x0_ = 0;
};

}  // namespace tubescope
