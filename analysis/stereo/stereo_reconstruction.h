// Stage 1 of processing: one stereo pair's images -> rectification with the calibration ->
// StereoSGBM (disparity range derived from the ROI box and the calibration) with the
// left-right consistency check -> sub-pixel disparity -> 3D points in the world frame, cut to
// the ROI box (paper 002 eq. 4), with the left image's intensity per point.
// With the DIC matcher (the default) SGBM only starts the match (optionally on the pair
// downscaled by coarse_scale): the rectified images are built with float maps and cubic
// interpolation, and on a grid of left pixels (dic_step_px apart) each correspondence is refined by
// IC-GN (analysis/stereo/dic_refine.h); points that do not converge, match poorly or straddle a
// depth edge are dropped, and every point carries its matching sigma.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/stereo/dic_refine.h"
#include "calibration/calibration.h"
#include "core/record/rig.h"
#include "core/util/options.h"

namespace tubescope {

// How a pair's correspondences are found: SGBM alone (1/16 px), or SGBM's match refined by
// image correlation on a grid of subsets (the default; docs/analysis.md compares them).
enum class Matcher { kSgbm, kDic };
constexpr std::array<NamedValue<Matcher>, 2> Names(Matcher) {
  return {{{Matcher::kSgbm, "sgbm"}, {Matcher::kDic, "dic"}}};
}

// Where the DIC matcher reads its subsets: in the rectified images (resampled by the float
// maps, cubic, matched along rows) or in the raw ones (the left camera's own pixels, the right
// camera's raw image by a 2D affine warp read along the epipolar curve; dic_epipolar.h).
enum class DicImages { kRectified, kRaw };
constexpr std::array<NamedValue<DicImages>, 2> Names(DicImages) {
  return {{{DicImages::kRectified, "rectified"}, {DicImages::kRaw, "raw"}}};
}

// The model of the affine subset's bias on a curved surface: each subset's own response from
// its gradients, or the same response r (r + 1) / 6 for every subset (d_xx + d_yy alone).
enum class CurvatureModel { kSubset, kUniform };
constexpr std::array<NamedValue<CurvatureModel>, 2> Names(CurvatureModel) {
  return {{{CurvatureModel::kSubset, "subset"}, {CurvatureModel::kUniform, "uniform"}}};
}

struct StereoOptions {
  int block_size = 3;               // SGBM block size (odd)
  bool three_way = true;            // MODE_SGBM_3WAY (fast) instead of MODE_SGBM
  int uniqueness_ratio = 10;        // %
  int speckle_window = 100;         // px; 0 disables the speckle filter
  int speckle_range = 2;            // disparity units of 1 px
  int lr_max_diff = 1;              // left-right consistency check tolerance (px); < 0 disables
  double disparity_margin_px = 8.;  // added on both ends of the ROI's disparity range
  bool crop_to_roi = true;          // match only where the ROI box appears (faster)
  int crop_margin_px = 32;          // around the ROI box's rectified image
  Matcher matcher = Matcher::kDic;
  int dic_step_px = 0;          // dic: refined left pixels this far apart; 0: from
  double dic_spacing_mm = 2.0;  // dic: ... this spacing on the surface (4 px on the default rig)
  int coarse_scale = 2;         // dic: SGBM on the pair downscaled by 1 or 2
  DicImages dic_images = DicImages::kRectified;  // dic: where the subsets are matched
  double max_dy_px = 0.5;                        // dic: a refined vertical offset beyond: dropped
  bool curvature_correction = true;  // dic: remove the affine subset's bias on curved surfaces
                                     // (shape_order 1; order 2 has none)
  CurvatureModel curvature_response = CurvatureModel::kSubset;  // dic: the bias's model
  double dic_outlier_px = 0.5;  // dic: farther from the grid neighbours' prediction: dropped
  // The IC-GN matcher's options for the tube: 11 x 11 subsets, stop at 0.01 px, 2 px allowed
  // between neighbouring SGBM disparities inside a subset (docs/decisions.md, "Stereo").
  DicOptions dic{.subset_radius = 5, .tolerance = 0.01, .max_neighbour_jump_px = 2.};

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("block_size", s.block_size);
    v("three_way", s.three_way);
    v("uniqueness_ratio", s.uniqueness_ratio);
    v("speckle_window", s.speckle_window);
    v("speckle_range", s.speckle_range);
    v("lr_max_diff", s.lr_max_diff);
    v("disparity_margin_px", s.disparity_margin_px);
    v("crop_to_roi", s.crop_to_roi);
    v("crop_margin_px", s.crop_margin_px);
    v("matcher", s.matcher);
    v("dic_step_px", s.dic_step_px);
    v("dic_spacing_mm", s.dic_spacing_mm);
    v("coarse_scale", s.coarse_scale);
    v("dic_images", s.dic_images);
    v("max_dy_px", s.max_dy_px);
    v("curvature_correction", s.curvature_correction);
    v("curvature_response", s.curvature_response);
    v("dic_outlier_px", s.dic_outlier_px);
    v("dic", s.dic);
  }
  void Check() const;
};

struct PairCloud {
  std::string pair;
  std::vector<Eigen::Vector3f> points;  // world frame, mm, inside the ROI box
  std::vector<std::uint8_t> intensity;  // left image grey level per point
  std::vector<float> sigma_px;          // dic: matching sigma of the disparity per point
  std::vector<float> disparity_px;      // dic: the refined disparity per point (diagnostics)
  std::size_t refine_attempts = 0;      // dic: grid pixels with a coarse match in the ROI
  std::size_t refine_iterations = 0;    // dic: IC-GN iterations, all attempts together
  std::size_t grid_outliers = 0;        // dic: converged matches dropped as outliers on the grid
  double noise_sigma = 0.;              // dic: image noise estimated from the pair (grey levels)
  double grid_spacing_mm = 0.;          // dic: the refined grid's spacing on the surface (median)
  int grid_step_px = 0;                 // dic: ... and in the rectified (raw variant: raw) image
  int min_disparity = 0, num_disparities = 0;
  double seconds = 0.;
};

// How far a matched point `p` (world) moves along the unit `direction` for a disparity error of
// `sigma_px`: a disparity error moves it along dP/dd = -(P - C) / d, C the left camera's centre
// (`camera`), d its disparity. Absolute value, mm.
inline double MatchingSigmaAlong(const Eigen::Vector3d& p, const Eigen::Vector3d& camera,
                                 double disparity_px, double sigma_px,
                                 const Eigen::Vector3d& direction) {
  return std::abs((p - camera).dot(direction)) / disparity_px * sigma_px;
}

// The rectified left camera's frame -> world (the left camera rotated by the pair's R1).
Eigen::Isometry3d WorldFromRectified(const CameraCalibration& left, const PairCalibration& pair);

// Bounding rectangle of the ROI box in the rectified left image, grown by `margin_px` and
// clipped to the image.
cv::Rect RoiRectifiedRect(const CameraCalibration& left, const PairCalibration& pair,
                          const Box& roi, int margin_px);

// Disparity range (px) in which the ROI box can appear for the rectified pair.
void RoiDisparityRange(const CameraCalibration& left, const PairCalibration& pair, const Box& roi,
                       double margin_px, int* min_disparity, int* num_disparities);

// Undistort+rectify maps of a pair (cv::initUndistortRectifyMap), built once per calibration
// and reused for every frame (~60 ms per pair saved).
struct RectifyMaps {
  cv::Mat left_x, left_y, right_x, right_y;      // CV_16SC2 + CV_16UC1 (fixed point, fast)
  cv::Mat left_fx, left_fy, right_fx, right_fy;  // CV_32FC1 (the raw-image DIC matcher's)
};
RectifyMaps MakeRectifyMaps(const CameraCalibration& left, const CameraCalibration& right,
                            const PairCalibration& pair, bool float_maps = true);
// Whether the options' matcher needs the float maps (the raw-image DIC matcher alone).
bool NeedsFloatMaps(const StereoOptions& o);

// Throws Error naming the pair if the images do not match the calibration. The rectification
// maps are built for this call.
PairCloud ReconstructPair(const cv::Mat& left_image, const cv::Mat& right_image,
                          const CameraCalibration& left, const CameraCalibration& right,
                          const PairCalibration& pair, const Box& roi_world,
                          const StereoOptions& options = {});
// The same with `maps` from MakeRectifyMaps with the same calibration (the DIC matcher needs
// the float maps: Error otherwise).
PairCloud ReconstructPair(const cv::Mat& left_image, const cv::Mat& right_image,
                          const CameraCalibration& left, const CameraCalibration& right,
                          const PairCalibration& pair, const Box& roi_world,
                          const StereoOptions& options, const RectifyMaps& maps);

}  // namespace tubescope
