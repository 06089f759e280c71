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
  SplinePixelGradients(left, &left_gx_, &left_gy_);
  right_ = BsplineImage(right);
  noise_ = 0.5 * (EstimateNoiseSigma(left) + EstimateNoiseSigma(right));
}

namespace {

// The warp of a subset in a rectified pair, on the offsets (dx, dy) from its centre:
// dx' = a dx + b dy + u, dy' = dy + v. Rows stay rows (the vertical offset v, from calibration
// error, is one number over a subset); the horizontal part is affine. These warps form a group,
// as inverse-compositional Gauss-Newton needs.
struct RowWarp {
  double a = 1., b = 0., u = 0., v = 0.;
  // This warp after the inverse of the increment (du, da, db, dv): W <- W o D^-1.
  void ComposeInverse(double du, double da, double db, double dv) {
    const double ai = 1. / (1. + da), bi = -db * ai, ui = (db * dv - du) * ai;
    u += a * ui + b * -dv;
    b += a * bi;
    a *= ai;
    v -= dv;
  }
};

}  // namespace

DicMatch DicMatcher::Refine(int x, int y, double d0, const DicMatch* shape) const {
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;
  DicMatch m;
  const int r = options_.subset_radius;
  if (x - r < 0 || y - r < 0 || x + r >= left_.cols || y + r >= left_.rows) return m;
  const int n = (2 * r + 1) * (2 * r + 1);

  // The reference subset: intensities, mean, norm, steepest-descent images, Hessian.
  std::vector<double> f(n);
  std::vector<Vec4> sd(n);
  double fm = 0.;
  int k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const double* fr = left_.ptr<double>(y + dy) + x;
    const double* gxr = left_gx_.ptr<double>(y + dy) + x;
    const double* gyr = left_gy_.ptr<double>(y + dy) + x;
    for (int dx = -r; dx <= r; ++dx, ++k) {
      const double gx = gxr[dx];
      f[k] = fr[dx];
      fm += f[k];
      sd[k] << gx, gx * dx, gx * dy, gyr[dx];
    }
  }
  fm /= n;
  double fss = 0.;
  Mat4 h = Mat4::Zero();
  for (int i = 0; i < n; ++i) {
    f[i] -= fm;
    fss += f[i] * f[i];
    h.noalias() += sd[i] * sd[i].transpose();
  }
  const double df = std::sqrt(fss);
  Eigen::LDLT<Mat4> solver(h);
  if (df < 1e-6 || solver.info() != Eigen::Success) return m;

  RowWarp w;
  w.u = -d0;
  if (shape) w.a += shape->ux, w.b = shape->uy, w.v = shape->dy;
  const double v0 = w.v;
  // One row of the right image's spline at the warped height, wide enough for |a - 1| <= 0.9.
  std::vector<double> row(static_cast<std::size_t>(4 * r + 8));
  std::vector<double> g(n);
  double dg = 0.;
  for (m.iterations = 1; m.iterations <= options_.max_iterations; ++m.iterations) {
    double gm = 0.;
    k = 0;
    for (int dy = -r; dy <= r; ++dy) {
      const double first = x - right_x0_ + w.u + w.b * dy - w.a * r;  // dx = -r
      const int x0 = static_cast<int>(std::floor(std::min(first, first + 2 * r * w.a))) - 1;
      right_.SampleRow(y + dy + w.v, x0, static_cast<int>(row.size()), row.data());
      for (int dx = -r; dx <= r; ++dx, ++k) {
        const double xp = first + w.a * (dx + r);
        const int ix = static_cast<int>(std::floor(xp));
        g[k] = Interpolate1D(&row[ix - 1 - x0], xp - ix);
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
    Vec4 b = Vec4::Zero();
    for (int i = 0; i < n; ++i) b.noalias() += sd[i] * (f[i] - df / dg * g[i]);
    const Vec4 dp = -solver.solve(b);
    w.ComposeInverse(dp[0], dp[1], dp[2], dp[3]);
    const bool finite = std::isfinite(w.a + w.b + w.u + w.v);
    if (!finite || std::abs(-w.u - d0) > 2. * options_.max_update_px ||
        std::abs(w.v - v0) > 2. * options_.max_update_px || std::abs(w.a - 1.) > 0.9 ||
        std::abs(w.b) > 1.) {
      break;  // diverged (or a shape the row buffer does not cover)
    }
    const double move = std::sqrt(dp[0] * dp[0] + dp[3] * dp[3] +
                                  r * r * (dp[1] * dp[1] + dp[2] * dp[2]));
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
  m.disparity = -w.u;
  m.dy = w.v;
  m.ux = w.a - 1., m.uy = w.b;
  m.sigma_px = std::sqrt(2. * noise_ * noise_ * solver.solve(Vec4::Unit(0))[0]);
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
    const DicMatch& start = *neighbour;  // the same vertical offset: rows stay rows
    const double predicted = neighbour->disparity - neighbour->ux * neighbour_dx;
    if (std::abs(predicted - d0) <= 1.) return Refine(x, y, predicted, &start);
  }
  return Refine(x, y, d0);
}

}  // namespace tubescope
