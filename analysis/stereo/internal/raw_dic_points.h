// Internal to analysis (stereo_reconstruction.cc): the DIC matcher's raw-image variant
// (StereoOptions::dic_images "raw"): subsets on a grid of the left camera's own
// pixels, matched along the epipolar curve in the right camera's raw image (dic_epipolar.h: the
// rectified matcher's shape function in the pair's rectification linearized at each match),
// started from SGBM's rectified match carried into the raw images; the match's exact
// rectified column gives the disparity; then the grid's outliers and the affine subset's
// curvature bias go, and the points are triangulated as the rectified variant's. Neither image
// is resampled before matching.
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "analysis/stereo/stereo_reconstruction.h"
#include "calibration/calibration.h"
#include "core/record/rig.h"

namespace tubescope::internal {

struct RawDicInput {
  const cv::Mat& left_raw;  // the cameras' images, 8-bit grey
  const cv::Mat& right_raw;
  const CameraCalibration& left;
  const CameraCalibration& right;
  const PairCalibration& pair;
  const RectifyMaps& maps;  // with the float maps
  cv::Rect crop;            // the rectified window the coarse map covers (image coordinates)
  cv::Rect box;             // the ROI box's rectified window, in the crop's coordinates
  const cv::Mat& coarse;    // CV_32F, the crop's size: SGBM's disparities, NaN where none
  int step_px;              // the grid's step in the left raw image
};

// Appends the points (with intensity, sigma and disparity) to `out` and fills its DIC fields.
void RawDicPoints(const RawDicInput& in, const Box& roi, const StereoOptions& o, PairCloud* out);

}  // namespace tubescope::internal
