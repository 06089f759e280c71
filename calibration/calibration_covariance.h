// The uncertainty of a pair's stereo calibration from its own least-squares
// problem. The problem cv::stereoCalibrate solves (both cameras' pinhole + OpenCV 5-term
// distortion, the right camera's pose relative to the left one, every board view's pose) is
// rebuilt in Ceres at OpenCV's solution and polished there; the covariance of the 24 camera
// parameters is (J^T J)^-1 with the board poses as nuisance parameters, scaled by the corner
// noise estimated from the residuals, sigma^2 = SSE / (m - n). There is no gauge freedom: the
// left camera's frame is the pair's frame and the boards' geometry is known.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <string>
#include <vector>

namespace tubescope {

// The parameter order of a pair's covariance (calibration.yaml key `covariance`):
// left fx fy cx cy k1 k2 p1 p2 k3, right (the same 9), the rotation R as an angle-axis vector
// (rad; X_right = R X_left + T), T (mm).
inline constexpr int kPairParameters = 24;
inline constexpr int kGaugeParameters = kPairParameters + 6;
const std::vector<std::string>& PairParameterNames();

struct PairCovariance {
  bool ok = false;
  std::string message;  // why not, when !ok
  Eigen::MatrixXd covariance;  // kPairParameters square
  double corner_sigma_px = 0.;  // the corner noise the residuals imply
  int observations = 0;         // residuals (2 per corner per image)
  int free_parameters = 0;      // camera parameters + 6 per view
  // How far Ceres's polish moved OpenCV's camera parameters, in their sigmas (the largest):
  // well below 1, the covariance describes OpenCV's solution too.
  double max_polish_sigma = 0.;
  // With a gauge view (the world board): the joint covariance (kGaugeParameters square) of the
  // 24 camera parameters and that view's pose, the board in the left camera as an angle-axis
  // vector (rad) then its translation (mm), in the residuals' own correlation: the world
  // board's corner noise moves the cameras and the world frame together. Empty without.
  Eigen::MatrixXd gauge_covariance;
  // That view's pose at the solution (the same order; the board in the left camera).
  Eigen::Matrix<double, 6, 1> gauge_pose = Eigen::Matrix<double, 6, 1>::Zero();
};

// `object` per view (board mm), `left`/`right` per view (the same corners in the same order).
// K/D: the stereo step's intrinsics (3x3, 1x5 CV_64F), T_right_left its pose. Fails (ok false,
// a message) where the problem is rank-deficient.
PairCovariance StereoCovariance(const std::vector<std::vector<cv::Point3f>>& object,
                                const std::vector<std::vector<cv::Point2f>>& left,
                                const std::vector<std::vector<cv::Point2f>>& right,
                                const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2,
                                const cv::Mat& D2, const Eigen::Isometry3d& T_right_left,
                                int gauge_view = -1);

// What the covariance means for stereo: a point `depth_mm` in front of the left camera, seen at
// left pixel `left_px`, projects into the right camera at q(parameters); the standard deviation
// of q (px) along x (the disparity's direction) and y (across the epipolar line), propagated
// linearly from the covariance (central differences at a thousandth of each sigma).
struct ProjectionSigma {
  cv::Point2f left_px;
  double x_px = 0., y_px = 0.;
};
std::vector<ProjectionSigma> ProjectionUncertainty(const Eigen::VectorXd& parameters,
                                                   const Eigen::MatrixXd& covariance,
                                                   cv::Size image_size, double depth_mm,
                                                   int cols, int rows);
// q for one left pixel and parameter vector (the function ProjectionUncertainty linearizes).
cv::Point2d RightProjection(const Eigen::VectorXd& parameters, cv::Point2f left_px,
                            double depth_mm);

// A pose as an angle-axis vector (rad) then a translation (mm), e.g. PairCovariance::gauge_pose
// or the 24 parameters' last six (R, T), and back.
Eigen::Isometry3d PoseFromAngleAxis(const Eigen::Matrix<double, 6, 1>& v);
Eigen::Matrix<double, 6, 1> AngleAxisFromPose(const Eigen::Isometry3d& T);

// The 24 parameters of a pair in the covariance's order (to compare with the truth).
Eigen::VectorXd PairParameters(const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2,
                               const cv::Mat& D2, const Eigen::Isometry3d& T_right_left);

}  // namespace tubescope
