#include "analysis/stereo/dic_epipolar.h"

#include <Eigen/Dense>

#include <cmath>
#include <vector>

#include "analysis/stereo/internal/dic_warp.h"
#include "core/util/error.h"

namespace tubescope {

using internal::RowWarp;
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

EpipolarDicMatcher::EpipolarDicMatcher(const cv::Mat& left, cv::Point left_origin,
                                       const cv::Mat& right, cv::Point right_origin,
                                       const DicOptions& options)
    : left_origin_(left_origin), right_origin_(right_origin), options_(options) {
  options_.Check();
  if (left.empty() || right.empty() || left.channels() != 1 || right.channels() != 1) {
    throw Error("DIC refinement (raw images): expected two one-channel images");
  }
  left.convertTo(left_, CV_64F);
  SplinePixelGradients(left, &left_gx_, &left_gy_);
  right_ = BsplineImage(right);
  noise_ = 0.5 * (EstimateNoiseSigma(left) + EstimateNoiseSigma(right));
}

namespace {

// The reference subset in the left camera's locally rectified frame: zero-mean intensities,
// their norm, the steepest-descent images of the rectified warp (u, a, b, v: gradients and
// offsets carried into that frame), the Hessian, the sums the iterations need, and the
// quadratic terms' columns (a displacement along the rectified rows, quadratic in the raw
// offsets: the grid's curvature).
struct ReferenceSubset {
  std::vector<double> f;
  std::vector<Vec4> sd;
  double norm = 0.;
  Mat4 h = Mat4::Zero();
  Vec4 sd_f = Vec4::Zero(), sd_sum = Vec4::Zero();
  Eigen::Matrix<double, 4, 3> quadratic = Eigen::Matrix<double, 4, 3>::Zero();
};

ReferenceSubset ReadSubset(const cv::Mat& image, const cv::Mat& gx, const cv::Mat& gy, int x, int y,
                           int r, const Eigen::Matrix2d& to_raw) {
  ReferenceSubset s;
  const std::size_t n = static_cast<std::size_t>((2 * r + 1) * (2 * r + 1));
  s.f.reserve(n), s.sd.reserve(n);
  const Eigen::Matrix2d to_rect = to_raw.inverse();
  const Eigen::Matrix2d grad_t = to_raw.transpose();  // raw gradient -> rectified gradient
  double mean = 0.;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Eigen::Vector2d g =
          grad_t * Eigen::Vector2d(gx.at<double>(y + dy, x + dx), gy.at<double>(y + dy, x + dx));
      const Eigen::Vector2d eta = to_rect * Eigen::Vector2d(dx, dy);
      s.f.push_back(image.at<double>(y + dy, x + dx));
      mean += s.f.back();
      s.sd.emplace_back(g.x(), g.x() * eta.x(), g.x() * eta.y(), g.y());
      s.quadratic.noalias() +=
          s.sd.back() *
          Eigen::RowVector3d(0.5 * g.x() * dx * dx, g.x() * dx * dy, 0.5 * g.x() * dy * dy);
    }
  }
  mean /= static_cast<double>(n);
  double ss = 0.;
  for (std::size_t k = 0; k < n; ++k) {
    s.f[k] -= mean;
    ss += s.f[k] * s.f[k];
    s.h.noalias() += s.sd[k] * s.sd[k].transpose();
    s.sd_f += s.sd[k] * s.f[k];
    s.sd_sum += s.sd[k];
  }
  s.norm = std::sqrt(ss);
  return s;
}

}  // namespace

EpipolarMatch EpipolarDicMatcher::Refine(int x, int y, const Eigen::Vector2d& start,
                                         const EpipolarFrame& frame) const {
  return RefineShaped(x, y, start, frame, nullptr);
}

EpipolarMatch EpipolarDicMatcher::Refine(int x, int y, const Eigen::Vector2d& start,
                                         const EpipolarFrame& frame,
                                         const EpipolarMatch& shape) const {
  return RefineShaped(x, y, start, frame, &shape);
}

EpipolarMatch EpipolarDicMatcher::RefineShaped(int x, int y, const Eigen::Vector2d& start,
                                               const EpipolarFrame& frame,
                                               const EpipolarMatch* shape) const {
  EpipolarMatch m;
  const int r = options_.subset_radius;
  const int lx = x - left_origin_.x, ly = y - left_origin_.y;
  if (lx - r < 0 || ly - r < 0 || lx + r >= left_.cols || ly + r >= left_.rows) return m;
  if (std::abs(frame.left.determinant()) < 1e-9) return m;
  const ReferenceSubset s = ReadSubset(left_, left_gx_, left_gy_, lx, ly, r, frame.left);
  Eigen::LDLT<Mat4> solver(s.h);
  if (s.norm < 1e-6 || solver.info() != Eigen::Success) return m;

  // The warp in rectified coordinates, relative to the start (u = v = 0 there); in the raw
  // images a subset offset xi lands at start + R (u, v) + R [a b; 0 1] L^-1 xi.
  RowWarp w;
  if (shape) w.a += shape->ux, w.b = shape->uy;
  const Eigen::Matrix2d left_inv = frame.left.inverse();
  const Eigen::Vector2d origin(right_origin_.x, right_origin_.y);
  auto affine = [&](const RowWarp& v) {
    Eigen::Matrix2d row;
    row << v.a, v.b, 0., 1.;
    return Eigen::Matrix2d(frame.right * row * left_inv);
  };
  auto centre = [&](const RowWarp& v) {
    return Eigen::Vector2d(start + frame.right * Eigen::Vector2d(v.u, v.v));
  };
  const std::size_t n = s.f.size();
  std::vector<double> g(n);
  double dg = 0.;
  for (m.iterations = 1; m.iterations <= options_.max_iterations; ++m.iterations) {
    const Eigen::Matrix2d A = affine(w);
    const double a[4] = {A(0, 0), A(0, 1), A(1, 0), A(1, 1)};
    const Eigen::Vector2d c = centre(w) - origin;
    right_.SampleAffine(c.x(), c.y(), a, r, g.data());
    // b = sum sd (f - |f| / |g| (g - mean g)), from the sums over g alone.
    double sum = 0., sum2 = 0.;
    Vec4 sd_g = Vec4::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      sum += g[k];
      sum2 += g[k] * g[k];
      sd_g.noalias() += s.sd[k] * g[k];
    }
    const double gm = sum / static_cast<double>(n);
    dg = std::sqrt(std::max(0., sum2 - sum * gm));
    if (dg < 1e-6) return m;
    const Vec4 b = s.sd_f - s.norm / dg * (sd_g - gm * s.sd_sum);
    const Vec4 dp = -solver.solve(b);
    w.ComposeInverse(dp.data(), 4);
    if (!std::isfinite(w.a + w.b + w.u + w.v) || std::abs(w.u) > 2. * options_.max_update_px ||
        std::abs(w.v) > 2. * options_.max_update_px || !w.Plausible(r)) {
      break;  // diverged, folded or grazing
    }
    const double move =
        std::sqrt(dp[0] * dp[0] + dp[3] * dp[3] + r * r * (dp[1] * dp[1] + dp[2] * dp[2]));
    if (move < options_.tolerance) {
      m.ok = true;
      break;
    }
  }
  m.iterations = std::min(m.iterations, options_.max_iterations);
  double gm = 0.;
  for (double v : g) gm += v;
  gm /= static_cast<double>(n);
  double znssd = 0.;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = s.f[k] / s.norm - (g[k] - gm) / dg;
    znssd += d * d;
  }
  m.zncc = 1. - 0.5 * znssd;
  m.centre = centre(w);
  m.shape = affine(w);
  m.ux = w.a - 1., m.uy = w.b;
  const Vec4 row = solver.solve(Vec4::Unit(0));  // row 0 of H^-1 (the disparity's)
  m.sigma_px = std::sqrt(2. * noise_ * noise_ * row[0]);
  const Eigen::RowVector3d c = row.transpose() * s.quadratic;
  m.curv_xx = c[0], m.curv_xy = c[1], m.curv_yy = c[2];
  m.ok = m.ok && m.zncc >= options_.min_zncc && std::abs(w.u) <= options_.max_update_px;
  return m;
}

}  // namespace tubescope
