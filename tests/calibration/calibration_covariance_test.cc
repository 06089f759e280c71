// The pair covariance's propagation to the right projection (linear) against
// sampling calibrations from the same covariance (Monte Carlo), and its YAML round trip.
#include "calibration/calibration_covariance.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <cstdio>
#include <random>

#include "calibration/calibration.h"
#include "tests/testing/example_pair.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

using testing::ExamplePairCovariance;
using testing::ExamplePairParameters;

TEST(CalibrationCovariance, ProjectionSigmaMatchesSamplingTheCovariance) {
  const Eigen::VectorXd p = ExamplePairParameters();
  const Eigen::MatrixXd c = ExamplePairCovariance();
  const double depth = 1500.;
  const auto grid = ProjectionUncertainty(p, c, cv::Size(1600, 1200), depth, 3, 2);
  ASSERT_EQ(grid.size(), 6u);
  const Eigen::MatrixXd L = c.llt().matrixL();
  std::mt19937 rng(19);
  std::normal_distribution<double> n01;
  const int n = 4000;  // the sampled sigma is within ~1.1 % (1 / sqrt(2 n)) of the true one
  for (const ProjectionSigma& s : grid) {
    const cv::Point2d q0 = RightProjection(p, s.left_px, depth);
    double sx = 0., sy = 0.;
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd z(kPairParameters);
      for (int k = 0; k < kPairParameters; ++k) z[k] = n01(rng);
      const cv::Point2d d = RightProjection(p + L * z, s.left_px, depth) - q0;
      sx += d.x * d.x, sy += d.y * d.y;
    }
    sx = std::sqrt(sx / n), sy = std::sqrt(sy / n);
    std::printf("left (%.0f, %.0f): linear %.4f / %.4f px, sampled %.4f / %.4f px\n", s.left_px.x,
                s.left_px.y, s.x_px, s.y_px, sx, sy);
    EXPECT_NEAR(s.x_px / sx, 1., 0.05);
    EXPECT_NEAR(s.y_px / sy, 1., 0.05);
  }
}

TEST(CalibrationCovariance, TravelsThroughCalibrationYaml) {
  Calibration cal;
  CameraCalibration a, b;
  a.id = "cam0", b.id = "cam1";
  a.image_size = b.image_size = cv::Size(1600, 1200);
  a.K = b.K = (cv::Mat_<double>(3, 3) << 2400., 0., 800., 0., 2400., 600., 0., 0., 1.);
  a.dist = b.dist = cv::Mat::zeros(1, 5, CV_64F);
  cal.cameras = {a, b};
  PairCalibration pair;
  pair.id = "A", pair.left = "cam0", pair.right = "cam1";
  pair.T_right_left.translation() = Eigen::Vector3d(-330., 0., 0.);
  pair.R1 = cv::Mat::eye(3, 3, CV_64F), pair.R2 = cv::Mat::eye(3, 3, CV_64F);
  pair.P1 = cv::Mat::eye(3, 4, CV_64F), pair.P2 = cv::Mat::eye(3, 4, CV_64F);
  pair.Q = cv::Mat::eye(4, 4, CV_64F);
  cv::eigen2cv(ExamplePairCovariance(), pair.covariance);
  pair.corner_sigma_px = 0.045;
  cal.pairs = {pair};
  testing::TempDir dir;
  cal.Save(dir.path() / "calibration.yaml");
  const Calibration back = Calibration::Load(dir.path() / "calibration.yaml");
  ASSERT_FALSE(back.pairs[0].covariance.empty());
  EXPECT_LT(cv::norm(back.pairs[0].covariance, pair.covariance, cv::NORM_INF), 1e-12);
  EXPECT_DOUBLE_EQ(back.pairs[0].corner_sigma_px, 0.045);

  pair.covariance.at<double>(4, 4) = -1.;  // not a covariance
  cal.pairs = {pair};
  cal.Save(dir.path() / "bad.yaml");
  try {
    Calibration::Load(dir.path() / "bad.yaml");
    ADD_FAILURE() << "a negative variance was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("pairs[0].covariance"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tubescope
