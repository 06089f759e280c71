#include "analysis/stereo/dic_refine.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/stereo/internal/dic_warp.h"
#include "core/util/error.h"

namespace tubescope {

void DicOptions::Check() const {
  options::ExpectInRange("subset_radius", subset_radius, 2, 50);
  options::ExpectInRange("shape_order", shape_order, 1, 2);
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

using internal::RowWarp;

DicMatch DicMatcher::Refine(int x, int y, double d0) const {
  return RefineShaped(x, y, d0, nullptr);
}

DicMatch DicMatcher::Refine(int x, int y, double d0, const DicMatch& shape) const {
  return RefineShaped(x, y, d0, &shape);
}

DicMatch DicMatcher::RefineShaped(int x, int y, double d0, const DicMatch* shape) const {
  return options_.shape_order == 2 ? RefineWith<7>(x, y, d0, shape)
                                   : RefineWith<4>(x, y, d0, shape);
}

namespace {

// The reference subset of the left image around (x, y) for shape order N (4: affine, 7: with
// the second-order terms): zero-mean intensities, their norm, the steepest-descent images and
// the Gauss-Newton Hessian; for N = 4 also the quadratic terms' columns against the affine ones
// (the curvature response).
template <int N>
struct RowSubset {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  std::vector<double> f;
  std::vector<VecN> sd;
  double df = 0.;
  MatN h = MatN::Zero();
  Eigen::Matrix<double, N, 3> h_quadratic = Eigen::Matrix<double, N, 3>::Zero();
};

template <int N>
RowSubset<N> ReadRowSubset(const cv::Mat& left, const cv::Mat& gx_image, const cv::Mat& gy_image,
                           int x, int y, int r) {
  const int n = (2 * r + 1) * (2 * r + 1);
  RowSubset<N> s;
  s.f.resize(n);
  s.sd.resize(n);
  double fm = 0.;
  int k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const double* fr = left.ptr<double>(y + dy) + x;
    const double* gxr = gx_image.ptr<double>(y + dy) + x;
    const double* gyr = gy_image.ptr<double>(y + dy) + x;
    for (int dx = -r; dx <= r; ++dx, ++k) {
      const double gx = gxr[dx];
      s.f[k] = fr[dx];
      fm += s.f[k];
      s.sd[k].template head<4>() << gx, gx * dx, gx * dy, gyr[dx];
      if constexpr (N == 7)
        s.sd[k].template tail<3>() << 0.5 * gx * dx * dx, gx * dx * dy, 0.5 * gx * dy * dy;
    }
  }
  fm /= n;
  double fss = 0.;
  k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx, ++k) {
      s.f[k] -= fm;
      fss += s.f[k] * s.f[k];
      s.h.noalias() += s.sd[k] * s.sd[k].transpose();
      if constexpr (N == 4) {
        // The quadratic terms' steepest-descent columns (as order 2's) against the affine ones.
        const double gx = s.sd[k][0];
        s.h_quadratic.noalias() +=
            s.sd[k] * Eigen::RowVector3d(0.5 * gx * dx * dx, gx * dx * dy, 0.5 * gx * dy * dy);
      }
    }
  }
  s.df = std::sqrt(fss);
  return s;
}

// The right image's spline at the warped subset, zero-mean, in `g`; returns its norm. `row` is
// a buffer for one row of the spline, wide enough for any plausible shape.
template <int N>
double SampleWarped(const BsplineImage& right, const internal::RowWarp& w, int x, int y, int r,
                    int right_x0, std::vector<double>& row, std::vector<double>& g) {
  const int n = (2 * r + 1) * (2 * r + 1);
  double gm = 0.;
  int k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const double base = x - right_x0;
    const double first = base + w.u + w.b * dy - w.a * r;  // dx = -r, affine part
    // The row's leftmost sample: an end of the affine row, a bound of the quadratic one.
    const double lo =
        N == 4 ? std::min(first, first + 2 * r * w.a)
               : base + w.X(0, dy) - (w.a + std::abs(w.e * dy)) * r - 0.5 * std::abs(w.c) * r * r;
    const int x0 = static_cast<int>(std::floor(lo)) - 1;
    right.SampleRow(y + dy + w.v, x0, static_cast<int>(row.size()), row.data());
    for (int dx = -r; dx <= r; ++dx, ++k) {
      const double xp = N == 4 ? first + w.a * (dx + r) : base + w.X(dx, dy);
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
  return std::sqrt(gss);
}

// How far an update moves the subset's corners (px).
template <int N>
double CornerMove(const Eigen::Matrix<double, N, 1>& dp, int r) {
  double move2 = dp[0] * dp[0] + dp[3] * dp[3] + r * r * (dp[1] * dp[1] + dp[2] * dp[2]);
  if constexpr (N == 7) {
    move2 += 0.25 * r * r * r * r * (dp[4] * dp[4] + 4. * dp[5] * dp[5] + dp[6] * dp[6]);
  }
  return std::sqrt(move2);
}

// The match's fields from the final warp: ZNCC, disparity, shape, sigma from the noise and the
// Hessian, the curvature response (N = 4).
template <int N>
void FillMatch(const RowSubset<N>& s, const Eigen::LDLT<typename RowSubset<N>::MatN>& solver,
               const std::vector<double>& g, double dg, const internal::RowWarp& w, double noise,
               DicMatch& m) {
  using VecN = typename RowSubset<N>::VecN;
  double znssd = 0.;
  for (std::size_t i = 0; i < s.f.size(); ++i) {
    const double e = s.f[i] / s.df - g[i] / dg;
    znssd += e * e;
  }
  m.zncc = 1. - 0.5 * znssd;
  m.disparity = -w.u;
  m.dy = w.v;
  m.ux = w.a - 1., m.uy = w.b;
  m.uxx = w.c, m.uxy = w.e, m.uyy = w.f;
  const VecN centre_row = solver.solve(VecN::Unit(0));  // row 0 of H^-1
  m.sigma_px = std::sqrt(2. * noise * noise * centre_row[0]);
  if constexpr (N == 4) {
    const Eigen::RowVector3d c = centre_row.transpose() * s.h_quadratic;
    m.curv_xx = c[0], m.curv_xy = c[1], m.curv_yy = c[2];
  }
}

}  // namespace

template <int N>
DicMatch DicMatcher::RefineWith(int x, int y, double d0, const DicMatch* shape) const {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  DicMatch m;
  const int r = options_.subset_radius;
  if (x - r < 0 || y - r < 0 || x + r >= left_.cols || y + r >= left_.rows) return m;
  const int n = (2 * r + 1) * (2 * r + 1);
  const RowSubset<N> s = ReadRowSubset<N>(left_, left_gx_, left_gy_, x, y, r);
  Eigen::LDLT<MatN> solver(s.h);
  if (s.df < 1e-6 || solver.info() != Eigen::Success) return m;

  RowWarp w;
  w.u = -d0;
  if (shape) {
    w.a += shape->ux, w.b = shape->uy, w.v = shape->dy;
    if (N == 7) w.c = shape->uxx, w.e = shape->uxy, w.f = shape->uyy;
  }
  const double v0 = w.v;
  // One row of the right image's spline at the warped height, wide enough for any plausible
  // shape (|a - 1| <= 0.9 and each second-order term moving the ends by at most r / 2).
  std::vector<double> row(static_cast<std::size_t>(7 * r + 8));
  std::vector<double> g(n);
  double dg = 0.;
  for (m.iterations = 1; m.iterations <= options_.max_iterations; ++m.iterations) {
    dg = SampleWarped<N>(right_, w, x, y, r, right_x0_, row, g);
    if (dg < 1e-6) return m;
    VecN b = VecN::Zero();
    for (int i = 0; i < n; ++i) b.noalias() += s.sd[i] * (s.f[i] - s.df / dg * g[i]);
    const VecN dp = -solver.solve(b);
    w.ComposeInverse(dp.data(), N);
    const bool finite = std::isfinite(w.a + w.b + w.u + w.v + w.c + w.e + w.f);
    if (!finite || std::abs(-w.u - d0) > 2. * options_.max_update_px ||
        std::abs(w.v - v0) > 2. * options_.max_update_px || !w.Plausible(r)) {
      break;  // diverged (or a shape the row buffer does not cover)
    }
    if (CornerMove<N>(dp, r) < options_.tolerance) {
      m.ok = true;
      break;
    }
  }
  m.iterations = std::min(m.iterations, options_.max_iterations);
  FillMatch<N>(s, solver, g, dg, w, noise_, m);
  m.ok =
      m.ok && m.zncc >= options_.min_zncc && std::abs(m.disparity - d0) <= options_.max_update_px;
  return m;
}

bool CoarseSubsetOnOneSurface(const cv::Mat& coarse, int x, int y, int r, double jump_px) {
  if (x - r < 0 || y - r < 0 || x + r >= coarse.cols || y + r >= coarse.rows) return false;
  const float jump = static_cast<float>(jump_px);
  for (int dy = -r; dy <= r; ++dy) {
    const float* row = coarse.ptr<float>(y + dy);
    const float* below = dy < r ? coarse.ptr<float>(y + dy + 1) : nullptr;
    for (int dx = -r; dx <= r; ++dx) {
      const float d = row[x + dx];
      const bool edge = !(d > 0.f) || (dx < r && !(std::abs(row[x + dx + 1] - d) <= jump)) ||
                        (below && !(std::abs(below[x + dx] - d) <= jump));
      if (edge) return false;  // invalid (NaN included) or a depth edge
    }
  }
  return true;
}

DicMatch DicMatcher::RefineFromMap(int x, int y, const cv::Mat& coarse) const {
  return RefineFromMapWith(x, y, coarse, nullptr, 0);
}

DicMatch DicMatcher::RefineFromMap(int x, int y, const cv::Mat& coarse, const DicMatch& neighbour,
                                   int neighbour_dx) const {
  return RefineFromMapWith(x, y, coarse, &neighbour, neighbour_dx);
}

DicMatch DicMatcher::RefineFromMapWith(int x, int y, const cv::Mat& coarse,
                                       const DicMatch* neighbour, int neighbour_dx) const {
  DicMatch m;
  const int r = options_.subset_radius;
  if (coarse.type() != CV_32F || coarse.size() != left_.size()) {
    throw Error("DIC refinement: the coarse disparity map must be CV_32F, the images' size");
  }
  if (x - r < 0 || y - r < 0 || x + r >= coarse.cols || y + r >= coarse.rows) return m;
  m.disparity = coarse.at<float>(y, x);
  if (!CoarseSubsetOnOneSurface(coarse, x, y, r, options_.max_neighbour_jump_px)) {
    m.on_one_surface = false;
    return m;
  }
  const double d0 = coarse.at<float>(y, x);
  if (neighbour && neighbour->ok) {
    const DicMatch& start = *neighbour;  // the same vertical offset: rows stay rows
    const double predicted = neighbour->disparity - neighbour->ux * neighbour_dx;
    if (std::abs(predicted - d0) <= 1.) return Refine(x, y, predicted, start);
  }
  return Refine(x, y, d0);
}

}  // namespace tubescope
