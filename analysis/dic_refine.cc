#include "analysis/dic_refine.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace tubescope {

void DicOptions::Check() const {
  options::ExpectInRange("subset_radius", subset_radius, 2, 50);
  options::ExpectInRange("max_iterations", max_iterations, 1, 1000);
  options::ExpectPositive("tolerance", tolerance);
  options::ExpectInRange("min_zncc", min_zncc, -1., 1.);
  options::ExpectPositive("max_update_px", max_update_px);
  options::ExpectNonNegative("max_neighbour_jump_px", max_neighbour_jump_px);
}

DicMatcher::DicMatcher(const cv::Mat& left, const cv::Mat& right, const DicOptions& options,
                       int right_x0)
    : options_(options), right_x0_(right_x0) {
  options_.Check();
  if (left.rows != right.rows || left.empty() || right.empty() || left.channels() != 1 ||
      right.channels() != 1) {
    throw Error("DIC refinement: expected two one-channel images with the same rows");
  }
  left.convertTo(left_, CV_64F);
  BsplineImage(left).PixelGradients(&left_gx_, &left_gy_);
  right_ = BsplineImage(right);
  noise_ = 0.5 * (EstimateNoiseSigma(left) + EstimateNoiseSigma(right));
}

DicMatch DicMatcher::Refine(int x, int y, double d0, const DicMatch* shape) const {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  DicMatch m;
  const int r = options_.subset_radius;
  if (x - r < 0 || y - r < 0 || x + r >= left_.cols || y + r >= left_.rows) return m;
  const int n = (2 * r + 1) * (2 * r + 1);

  // The reference subset: intensities, mean, norm, steepest-descent images, Hessian.
  std::vector<double> f(n);
  std::vector<Vec6> sd(n);
  double fm = 0.;
  int k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const double* fr = left_.ptr<double>(y + dy) + x;
    const double* gxr = left_gx_.ptr<double>(y + dy) + x;
    const double* gyr = left_gy_.ptr<double>(y + dy) + x;
    for (int dx = -r; dx <= r; ++dx, ++k) {
      const double gx = gxr[dx], gy = gyr[dx];
      f[k] = fr[dx];
      fm += f[k];
      sd[k] << gx, gx * dx, gx * dy, gy, gy * dx, gy * dy;
    }
  }
  fm /= n;
  double fss = 0.;
  Mat6 h = Mat6::Zero();
  for (int i = 0; i < n; ++i) {
    f[i] -= fm;
    fss += f[i] * f[i];
    h.noalias() += sd[i] * sd[i].transpose();
  }
  const double df = std::sqrt(fss);
  Eigen::LDLT<Mat6> solver(h);
  if (df < 1e-6 || solver.info() != Eigen::Success) return m;

  // Warp W(p): x' = x + dx + u + ux dx + uy dy, y' = y + dy + v + vx dx + vy dy, as a 3x3.
  Eigen::Matrix3d w = Eigen::Matrix3d::Identity();
  w(0, 2) = -d0;
  if (shape) {
    w(0, 0) += shape->ux, w(0, 1) = shape->uy, w(1, 0) = shape->vx, w(1, 1) += shape->vy;
    w(1, 2) = shape->dy;
  }
  std::vector<double> g(n);
  double dg = 0.;
  for (m.iterations = 1; m.iterations <= options_.max_iterations; ++m.iterations) {
    double gm = 0.;
    k = 0;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++k) {
        const double wx = x + w(0, 0) * dx + w(0, 1) * dy + w(0, 2) - right_x0_;
        const double wy = y + w(1, 0) * dx + w(1, 1) * dy + w(1, 2);
        g[k] = right_.Value(wx, wy);
        gm += g[k];
      }
    }
    gm /= n;
    double gss = 0.;
    for (double& v : g) {
      v -= gm;
      gss += v * v;
    }
    dg = std::sqrt(gss);
    if (dg < 1e-6) return m;
    Vec6 b = Vec6::Zero();
    for (int i = 0; i < n; ++i) b.noalias() += sd[i] * (f[i] - df / dg * g[i]);
    const Vec6 dp = -solver.solve(b);
    // Inverse composition: W(p) <- W(p) W(dp)^-1.
    Eigen::Matrix3d wd = Eigen::Matrix3d::Identity();
    wd << 1. + dp[1], dp[2], dp[0], dp[4], 1. + dp[5], dp[3], 0., 0., 1.;
    w = w * wd.inverse();
    if (!w.allFinite() || std::abs(-w(0, 2) - d0) > 2. * options_.max_update_px) break;  // diverged
    const double move = std::sqrt(dp[0] * dp[0] + dp[3] * dp[3] +
                                  r * r * (dp[1] * dp[1] + dp[2] * dp[2] + dp[4] * dp[4] +
                                           dp[5] * dp[5]));
    if (move < options_.tolerance) {
      m.converged = true;
      break;
    }
  }
  m.iterations = std::min(m.iterations, options_.max_iterations);
  double znssd = 0.;
  for (int i = 0; i < n; ++i) {
    const double e = f[i] / df - g[i] / dg;
    znssd += e * e;
  }
  m.zncc = 1. - 0.5 * znssd;
  m.disparity = -w(0, 2);
  m.dy = w(1, 2);
  m.ux = w(0, 0) - 1., m.uy = w(0, 1), m.vx = w(1, 0), m.vy = w(1, 1) - 1.;
  m.sigma_px = std::sqrt(2. * noise_ * noise_ * solver.solve(Vec6::Unit(0))[0]);
  m.converged = m.converged && m.zncc >= options_.min_zncc &&
                std::abs(m.disparity - d0) <= options_.max_update_px;
  return m;
}

DicMatch DicMatcher::RefineFromMap(int x, int y, const cv::Mat& coarse, const DicMatch* neighbour,
                                   int neighbour_dx) const {
  DicMatch m;
  const int r = options_.subset_radius;
  if (coarse.type() != CV_32F || coarse.size() != left_.size()) {
    throw Error("DIC refinement: the coarse disparity map must be CV_32F, the images' size");
  }
  if (x - r < 0 || y - r < 0 || x + r >= coarse.cols || y + r >= coarse.rows) return m;
  m.disparity = coarse.at<float>(y, x);
  const float jump = static_cast<float>(options_.max_neighbour_jump_px);
  for (int dy = -r; dy <= r; ++dy) {
    const float* row = coarse.ptr<float>(y + dy);
    const float* below = dy < r ? coarse.ptr<float>(y + dy + 1) : nullptr;
    for (int dx = -r; dx <= r; ++dx) {
      const float d = row[x + dx];
      const bool edge = !(d > 0.f) || (dx < r && !(std::abs(row[x + dx + 1] - d) <= jump)) ||
                        (below && !(std::abs(below[x + dx] - d) <= jump));
      if (edge) {  // invalid (NaN included) or a depth edge
        m.on_one_surface = false;
        return m;
      }
    }
  }
  const double d0 = coarse.at<float>(y, x);
  if (neighbour && neighbour->converged) {
    DicMatch start = *neighbour;
    start.dy += neighbour->vx * neighbour_dx;
    const double predicted = neighbour->disparity - neighbour->ux * neighbour_dx;
    if (std::abs(predicted - d0) <= 1.) return Refine(x, y, predicted, &start);
  }
  return Refine(x, y, d0);
}

}  // namespace tubescope
