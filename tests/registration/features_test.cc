// Sparse feature correspondences on real stereo data with ground truth (Middlebury 2003 Cones
// and Teddy, tests/data/stereo): each view lifted to 3D through its own ground-truth
// disparity, so the true motion between the two views' clouds is the baseline, exactly.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "core/record/pose.h"
#include "core/util/error.h"
#include "registration/features.h"
#include "registration/icp.h"

namespace tubescope {
namespace {
namespace fs = std::filesystem;

const fs::path kStereo = fs::path(TUBESCOPE_TEST_DATA_DIR) / "stereo";
constexpr double kFocal = 500., kBaseline = 100.;  // any values: the truth is (B, 0, 0)

// XYZ image (mm) of a view from its ground-truth disparity (value / 4, 0 = unknown).
cv::Mat XyzFromDisparity(const cv::Mat& disparity_pgm) {
  cv::Mat xyz(disparity_pgm.size(), CV_32FC3,
              cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  const double cx = disparity_pgm.cols / 2., cy = disparity_pgm.rows / 2.;
  for (int y = 0; y < xyz.rows; ++y) {
    for (int x = 0; x < xyz.cols; ++x) {
      const double d = disparity_pgm.at<std::uint8_t>(y, x) / 4.;
      if (d <= 0.) continue;
      const double s = kBaseline / d;
      xyz.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>((x - cx) * s), static_cast<float>((y - cy) * s),
                    static_cast<float>(kFocal * s));
    }
  }
  return xyz;
}

void Errors(const Eigen::Isometry3d& T_left_right, double* deg, double* mm) {
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation().x() = kBaseline;  // p_left = p_right + (B, 0, 0)
  {
    const PoseDelta delta = PoseDifference(truth, T_left_right);
    *deg = delta.degrees;
    *mm = delta.millimetres;
  }
}

TEST(Features, RealStereoViewsGiveTheBaseline) {
  for (const char* scene : {"middlebury-2003-cones", "middlebury-2003-teddy"}) {
    const fs::path dir = kStereo / scene;
    const cv::Mat left = cv::imread((dir / "im2.png").string(), cv::IMREAD_GRAYSCALE),
                  right = cv::imread((dir / "im6.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat xyz_left = XyzFromDisparity(
                      cv::imread((dir / "disp2.pgm").string(), cv::IMREAD_GRAYSCALE)),
                  xyz_right = XyzFromDisparity(
                      cv::imread((dir / "disp6.pgm").string(), cv::IMREAD_GRAYSCALE));
    ASSERT_FALSE(left.empty()) << dir;
    for (FeatureKind kind : {FeatureKind::kSift, FeatureKind::kOrb}) {
      FeatureOptions fo;
      fo.kind = kind;
      const FeatureCloud a = ExtractFeatures(left, xyz_left, fo),
                         b = ExtractFeatures(right, xyz_right, fo);
      const Matches all = MatchReciprocal(a, b);
      // RANSAC from nothing.
      Eigen::Isometry3d T_ransac;
      const Matches inliers = RejectRansac(all, a.points, b.points, 15., 2000, &T_ransac);
      const Eigen::Isometry3d T = RigidFromMatches(inliers, a.points, b.points);
      double deg = 0., mm = 0.;
      Errors(T, &deg, &mm);
      // Distance rejection from a rough guess (the clouds "quite well aligned"): 15 mm off.
      Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
      guess.translation() = Eigen::Vector3d(kBaseline - 12., 6., 6.);
      const Matches near = RejectByDistance(all, a.points, b.points, guess, 40.);
      double deg2 = 0., mm2 = 0.;
      Errors(RigidFromMatches(near, a.points, b.points), &deg2, &mm2);
      std::printf(
          "%s %s: %d / %d keypoints (%zu / %zu with 3D), %zu reciprocal matches; RANSAC "
          "%zu inliers: error %.3f deg, %.2f mm; distance rejector %zu kept: %.3f deg, "
          "%.2f mm\n",
          scene, ToString(kind).c_str(), a.detected, b.detected, a.points.size(), b.points.size(),
          all.size(), inliers.size(), deg, mm, near.size(), deg2, mm2);
      EXPECT_GT(all.size(), 100u);
      EXPECT_GT(inliers.size(), all.size() / 3);
      // Depth from a quarter-pixel disparity at ~1.5 m: ~3 mm per point; over hundreds of pairs.
      EXPECT_LT(deg, 0.3) << scene << " " << ToString(kind);
      EXPECT_LT(mm, 2.) << scene << " " << ToString(kind);
      EXPECT_LT(mm2, 3.) << scene << " " << ToString(kind);  // a few outliers within 40 mm stay
    }
  }
}

TEST(Features, BadInputsAreNamed) {
  const cv::Mat image(10, 10, CV_8UC1, cv::Scalar(0)), small(5, 5, CV_32FC3);
  try {
    ExtractFeatures(image, small);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("10x10"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RigidFromMatches({{0, 0}}, {Eigen::Vector3f::Zero()}, {Eigen::Vector3f::Zero()}),
               Error);
  EXPECT_THROW(ParseFeatureKind("surf"), Error);
}

}  // namespace
}  // namespace tubescope
