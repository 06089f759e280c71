#include "calibration/calibration_covariance.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

namespace tubescope {
namespace {

// OpenCV's camera model: pinhole with fx fy cx cy, distortion k1 k2 p1 p2 k3 (in[4..8]).
template <class T>
void Project(const T* in, const T* X, T* uv) {
  const T x = X[0] / X[2], y = X[1] / X[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (in[4] + r2 * (in[5] + r2 * in[8]));
  const T xd = x * radial + T(2) * in[6] * x * y + in[7] * (r2 + T(2) * x * x);
  const T yd = y * radial + in[6] * (r2 + T(2) * y * y) + T(2) * in[7] * x * y;
  uv[0] = in[0] * xd + in[2];
  uv[1] = in[1] * yd + in[3];
}

// One board corner seen by both cameras: 4 residuals (px).
struct CornerResidual {
  CornerResidual(const cv::Point3f& p, const cv::Point2f& l, const cv::Point2f& r)
      : board{p.x, p.y, p.z}, left{l.x, l.y}, right{r.x, r.y} {}
  template <class T>
  bool operator()(const T* intr_l, const T* intr_r, const T* rot, const T* trans, const T* pose,
                  T* res) const {
    const T p[3] = {T(board[0]), T(board[1]), T(board[2])};
    T xl[3], xr[3], uv[2];
    ceres::AngleAxisRotatePoint(pose, p, xl);
    for (int i = 0; i < 3; ++i) xl[i] += pose[3 + i];
    ceres::AngleAxisRotatePoint(rot, xl, xr);
    for (int i = 0; i < 3; ++i) xr[i] += trans[i];
    Project(intr_l, xl, uv);
    res[0] = uv[0] - T(left[0]);
    res[1] = uv[1] - T(left[1]);
    Project(intr_r, xr, uv);
    res[2] = uv[0] - T(right[0]);
    res[3] = uv[1] - T(right[1]);
    return true;
  }
  double board[3], left[2], right[2];
};

std::array<double, 9> Intrinsics(const cv::Mat& K, const cv::Mat& D) {
  const cv::Mat d = D.reshape(1, 1);
  return {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2),
          d.at<double>(0),    d.at<double>(1),    d.at<double>(2),    d.at<double>(3),
          d.at<double>(4)};
}

Eigen::Vector3d AngleAxis(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

const std::vector<std::string>& PairParameterNames() {
  static const std::vector<std::string> names = {
      "left.fx",  "left.fy",  "left.cx",  "left.cy",  "left.k1",  "left.k2",
      "left.p1",  "left.p2",  "left.k3",  "right.fx", "right.fy", "right.cx",
      "right.cy", "right.k1", "right.k2", "right.p1", "right.p2", "right.k3",
      "R.rx",     "R.ry",     "R.rz",     "T.x",      "T.y",      "T.z"};
  return names;
}

Eigen::Isometry3d PoseFromAngleAxis(const Eigen::Matrix<double, 6, 1>& v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d aa = v.head<3>();
  if (aa.norm() > 0.) T.linear() = Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix();
  T.translation() = v.tail<3>();
  return T;
}

Eigen::Matrix<double, 6, 1> AngleAxisFromPose(const Eigen::Isometry3d& T) {
  Eigen::Matrix<double, 6, 1> v;
  v << AngleAxis(T.linear()), T.translation();
  return v;
}

Eigen::VectorXd PairParameters(const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2,
                               const cv::Mat& D2, const Eigen::Isometry3d& T_right_left) {
  Eigen::VectorXd v(kPairParameters);
  const auto l = Intrinsics(K1, D1), r = Intrinsics(K2, D2);
  for (int i = 0; i < 9; ++i) v[i] = l[i], v[9 + i] = r[i];
  v.segment<6>(18) = AngleAxisFromPose(T_right_left);
  return v;
}

cv::Point2d RightProjection(const Eigen::VectorXd& p, cv::Point2f left_px, double depth_mm) {
  const auto camera = [&](int o, cv::Mat* K, cv::Mat* D) {
    *K = (cv::Mat_<double>(3, 3) << p[o], 0., p[o + 2], 0., p[o + 1], p[o + 3], 0., 0., 1.);
    *D = (cv::Mat_<double>(1, 5) << p[o + 4], p[o + 5], p[o + 6], p[o + 7], p[o + 8]);
  };
  cv::Mat K1, D1, K2, D2;
  camera(0, &K1, &D1);
  camera(9, &K2, &D2);
  const std::vector<cv::Point2d> in{cv::Point2d(left_px.x, left_px.y)};
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(in, normalized, K1, D1, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  const std::vector<cv::Point3d> x{{depth_mm * normalized[0].x, depth_mm * normalized[0].y,
                                    depth_mm}};
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << p[18], p[19], p[20]);
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << p[21], p[22], p[23]);
  std::vector<cv::Point2d> out;
  cv::projectPoints(x, rvec, tvec, K2, D2, out);
  return out[0];
}

std::vector<ProjectionSigma> ProjectionUncertainty(const Eigen::VectorXd& parameters,
                                                   const Eigen::MatrixXd& covariance,
                                                   cv::Size size, double depth_mm, int cols,
                                                   int rows) {
  std::vector<ProjectionSigma> grid;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      ProjectionSigma s;
      s.left_px = cv::Point2f(static_cast<float>((i + 0.5) * size.width / cols),
                              static_cast<float>((j + 0.5) * size.height / rows));
      Eigen::Matrix<double, 2, Eigen::Dynamic> J(2, kPairParameters);
      for (int k = 0; k < kPairParameters; ++k) {
        const double h = 1e-3 * std::sqrt(std::max(covariance(k, k), 1e-30));
        Eigen::VectorXd a = parameters, b = parameters;
        a[k] += h, b[k] -= h;
        const cv::Point2d d = RightProjection(a, s.left_px, depth_mm) -
                              RightProjection(b, s.left_px, depth_mm);
        J(0, k) = d.x / (2. * h), J(1, k) = d.y / (2. * h);
      }
      const Eigen::Matrix2d c = J * covariance * J.transpose();
      s.x_px = std::sqrt(c(0, 0)), s.y_px = std::sqrt(c(1, 1));
      grid.push_back(s);
    }
  }
  return grid;
}

namespace {

// The joint covariance of parameter blocks (each of `sizes`, at `starts` in an n-vector) at the
// problem's solution, times `scale`; nullopt where the Jacobian is rank-deficient.
std::optional<Eigen::MatrixXd> CovarianceOfBlocks(ceres::Problem& problem,
                                                  const std::vector<const double*>& blocks,
                                                  const std::vector<int>& sizes,
                                                  const std::vector<int>& starts, int n,
                                                  double scale) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < blocks.size(); ++a) {
    for (std::size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a], blocks[b]);
  }
  if (!covariance.Compute(pairs, &problem)) return std::nullopt;
  Eigen::MatrixXd joint = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t a = 0; a < blocks.size(); ++a) {
    for (std::size_t b = a; b < blocks.size(); ++b) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(sizes[a],
                                                                                   sizes[b]);
      covariance.GetCovarianceBlock(blocks[a], blocks[b], block.data());
      joint.block(starts[a], starts[b], sizes[a], sizes[b]) = scale * block;
      joint.block(starts[b], starts[a], sizes[b], sizes[a]) = scale * block.transpose();
    }
  }
  return joint;
}

// The largest |moved_i| / sigma_i under `covariance`.
double LargestInSigmas(const Eigen::VectorXd& moved, const Eigen::MatrixXd& covariance) {
  double largest = 0.;
  for (int i = 0; i < moved.size(); ++i) {
    largest = std::max(largest, std::abs(moved[i]) / std::sqrt(covariance(i, i)));
  }
  return largest;
}

}  // namespace

PairCovariance StereoCovariance(const std::vector<std::vector<cv::Point3f>>& object,
                                const std::vector<std::vector<cv::Point2f>>& left,
                                const std::vector<std::vector<cv::Point2f>>& right,
                                const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2,
                                const cv::Mat& D2, const Eigen::Isometry3d& T_right_left,
                                int gauge_view) {
  PairCovariance out;
  std::array<double, 9> intr_l = Intrinsics(K1, D1), intr_r = Intrinsics(K2, D2);
  Eigen::Vector3d rot = AngleAxis(T_right_left.linear()), trans = T_right_left.translation();
  std::vector<std::array<double, 6>> poses(object.size());
  ceres::Problem problem;
  for (std::size_t v = 0; v < object.size(); ++v) {
    cv::Mat rvec, tvec;  // the board's pose in the left camera, from its corners alone
    cv::solvePnP(object[v], left[v], K1, D1, rvec, tvec);
    for (int i = 0; i < 3; ++i) poses[v][i] = rvec.at<double>(i), poses[v][3 + i] = tvec.at<double>(i);
    for (std::size_t k = 0; k < object[v].size(); ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 4, 9, 9, 3, 3, 6>(
          new CornerResidual(object[v][k], left[v][k], right[v][k]));
      problem.AddResidualBlock(cost, nullptr, intr_l.data(), intr_r.data(), rot.data(),
                               trans.data(), poses[v].data());
      out.observations += 4;
    }
  }
  out.free_parameters = kPairParameters + 6 * static_cast<int>(object.size());
  if (out.observations <= out.free_parameters) {
    out.message = "fewer residuals than parameters";
    return out;
  }
  // The covariance is taken where Ceres's polish ends; how far that is from OpenCV's cameras is
  // reported in their sigmas.
  const std::array<double, 9> opencv_l = intr_l, opencv_r = intr_r;
  const Eigen::Vector3d opencv_rot = rot, opencv_trans = trans;
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const double dof = out.observations - out.free_parameters;
  out.corner_sigma_px = std::sqrt(2. * summary.final_cost / dof);

  std::vector<const double*> blocks = {intr_l.data(), intr_r.data(), rot.data(), trans.data()};
  std::vector<int> sizes = {9, 9, 3, 3}, starts = {0, 9, 18, 21};
  const bool gauge = gauge_view >= 0 && gauge_view < static_cast<int>(poses.size());
  if (gauge) {
    blocks.push_back(poses[static_cast<std::size_t>(gauge_view)].data());
    sizes.push_back(6), starts.push_back(kPairParameters);
  }
  const std::optional<Eigen::MatrixXd> covariance =
      CovarianceOfBlocks(problem, blocks, sizes, starts, gauge ? kGaugeParameters : kPairParameters,
                         out.corner_sigma_px * out.corner_sigma_px);
  if (!covariance) {
    out.message = "the calibration's Jacobian is rank-deficient (too few or too similar views)";
    return out;
  }
  const Eigen::MatrixXd& joint = *covariance;
  out.covariance = joint.topLeftCorner(kPairParameters, kPairParameters);
  if (gauge) {
    out.gauge_covariance = joint;
    for (int i = 0; i < 6; ++i) out.gauge_pose[i] = poses[static_cast<std::size_t>(gauge_view)][i];
  }
  Eigen::VectorXd moved(kPairParameters);
  for (int i = 0; i < 9; ++i) moved[i] = intr_l[i] - opencv_l[i], moved[9 + i] = intr_r[i] - opencv_r[i];
  moved.segment<3>(18) = rot - opencv_rot;
  moved.segment<3>(21) = trans - opencv_trans;
  out.max_polish_sigma = LargestInSigmas(moved, out.covariance);
  out.ok = true;
  return out;
}

}  // namespace tubescope
