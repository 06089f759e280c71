// Sparse feature correspondences (seed 001, "correspondence estimation"): keypoints with
// descriptors found in a view's colour/grey image (SIFT or ORB, OpenCV) and lifted to 3D
// through the view's XYZ image (organized cloud), reciprocal matching of the descriptors with
// FLANN (kd-trees for SIFT, LSH for ORB), and either a distance rejector (pairs whose 3D
// positions are too far apart under the current estimate) or a RANSAC rejector (pairs that do
// not agree with a common rigid transform), PCL's rejectors both. The surviving pairs give the
// rigid transform (SVD) and the links of the multi-view graph (multiview.h).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <string>
#include <utility>
#include <vector>

#include "core/util/options.h"
#include "registration/icp.h"

namespace tubescope {

enum class FeatureKind { kSift, kOrb };
std::string ToString(FeatureKind k);  // "sift", "orb"
FeatureKind ParseFeatureKind(const std::string& s);

struct FeatureOptions {
  FeatureKind kind = FeatureKind::kSift;
  int max_features = 4000;

  void Check() const;  // throws OptionError naming the field
};

struct FeatureCloud {
  Cloud points;  // 3D position of each kept keypoint (the XYZ image's frame)
  std::vector<Eigen::Vector2f> pixels;
  cv::Mat descriptors;  // one row per point (CV_32F for SIFT, CV_8U for ORB)
  FeatureKind kind = FeatureKind::kSift;
  int detected = 0;  // keypoints before dropping those without a 3D point
};

// `image`: 8-bit grey or BGR; `xyz`: CV_32FC3 of the same size, NaN where there is no point.
FeatureCloud ExtractFeatures(const cv::Mat& image, const cv::Mat& xyz,
                             const FeatureOptions& options = {});

using Matches = std::vector<std::pair<int, int>>;  // (index in a, index in b)

// Pairs (i, j) where j is i's nearest descriptor in b and i is j's nearest in a.
Matches MatchReciprocal(const FeatureCloud& a, const FeatureCloud& b);

// Keeps pairs whose points are within max_mm once b's points are moved by T_a_b.
Matches RejectByDistance(const Matches& m, const Cloud& a, const Cloud& b,
                         const Eigen::Isometry3d& T_a_b, double max_mm);

// RANSAC over rigid transforms (PCL CorrespondenceRejectorSampleConsensus): the inliers
// within threshold_mm; *T_a_b gets the transform of the best hypothesis.
Matches RejectRansac(const Matches& m, const Cloud& a, const Cloud& b, double threshold_mm,
                     int iterations, Eigen::Isometry3d* T_a_b);

// Least-squares rigid transform T_a_b taking b's matched points onto a's (SVD). Needs 3 pairs.
Eigen::Isometry3d RigidFromMatches(const Matches& m, const Cloud& a, const Cloud& b);

}  // namespace tubescope
