// Multi-view model building (seed 001's pipeline without the board): views of one object, each
// an image with its XYZ image (an organized coloured cloud); SIFT/ORB features of consecutive
// views (and of the last and the first, for a closed loop) are matched reciprocally, RANSAC
// gives each pair's transform and its inlier matches, the chain of pair transforms gives the
// initial poses (view 0 = the model frame), and LUM (or ELCH) refines all poses at once on the
// inlier matches.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "analysis/registration/features.h"
#include "analysis/registration/multiview.h"

namespace tubescope {

struct ViewImage {
  std::string name;
  cv::Mat image;  // 8-bit grey or BGR
  cv::Mat xyz;    // CV_32FC3, same size, NaN = no point
};

struct ViewRegistrationOptions {
  FeatureOptions features;
  double ransac_threshold_mm = 5.;
  int ransac_iterations = 5000;
  bool closed_loop = true;  // also link the last view to the first
  bool refine = true;       // run the loop closure after the chain
  LoopOptions loop;
};

struct ViewLinkReport {
  int from = 0, to = 0;
  int matches = 0, inliers = 0;
  double inlier_rms_mm = 0.;  // of the inliers under the pair's own transform
};

struct ViewRegistration {
  std::vector<Eigen::Matrix4d> chained;  // view -> view 0 from the pair transforms alone
  std::vector<Eigen::Matrix4d> poses;    // after the loop closure (= chained without refine)
  std::vector<ViewLinkReport> links;
  double match_rms_chained_mm = 0., match_rms_mm = 0.;
};

// Throws Error naming the views when a consecutive pair has fewer than 3 inliers (the chain
// would break).
ViewRegistration RegisterViews(const std::vector<ViewImage>& views,
                               const ViewRegistrationOptions& options = {});

}  // namespace tubescope
