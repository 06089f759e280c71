#include "analysis/stereo/dic_refine.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/stereo/internal/dic_warp.h"
#include "core/util/error.h"
#include "core/util/simd.h"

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
  left.convertTo(left_, CV_32F);
  SplinePixelGradients(left, &left_gx_, &left_gy_, CV_32F);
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
// the second-order terms): zero-mean intensities, their norm, the steepest-descent images (row
// m of the subset's n pixels at sd[m n]; rows N.. unused but by the curvature response), their sums
// and their sums against the intensities, the Gauss-Newton Hessian; for N = 4 also the quadratic
// terms' columns against the affine ones (the curvature response).
template <int N>
struct RowSubset {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  std::vector<double> f;
  std::vector<double> sd;
  VecN sd_f = VecN::Zero(), sd_sum = VecN::Zero();
  double df = 0.;
  MatN h = MatN::Zero();
  Eigen::Matrix<double, N, 3> h_quadratic = Eigen::Matrix<double, N, 3>::Zero();
};

// sum_k a[k] b[k] and sum_k a[k] (a vectorized reduction).
TUBESCOPE_SIMD_CLONES double Dot(const double* a, const double* b, int n) {
  double sum = 0.;
#pragma omp simd reduction(+ : sum)
  for (int k = 0; k < n; ++k) sum += a[k] * b[k];
  return sum;
}
TUBESCOPE_SIMD_CLONES double Sum(const double* a, int n) {
  double sum = 0.;
#pragma omp simd reduction(+ : sum)
  for (int k = 0; k < n; ++k) sum += a[k];
  return sum;
}

template <int N>
RowSubset<N> ReadRowSubset(const cv::Mat& left, const cv::Mat& gx_image, const cv::Mat& gy_image,
                           int x, int y, int r) {
  const int n = (2 * r + 1) * (2 * r + 1);
  RowSubset<N> s;
  s.f.resize(n);
  // Seven rows whatever N: the quadratic terms' (rows 4-6) are order 2's last steepest-descent
  // images, and with N = 4 they give the curvature response.
  s.sd.resize(7 * static_cast<std::size_t>(n));
  double* const q = s.sd.data() + 4 * n;
  int k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const float* fr = left.ptr<float>(y + dy) + x;
    const float* gxr = gx_image.ptr<float>(y + dy) + x;
    const float* gyr = gy_image.ptr<float>(y + dy) + x;
    for (int dx = -r; dx <= r; ++dx, ++k) {
      const double gx = gxr[dx];
      s.f[k] = fr[dx];
      s.sd[k] = gx, s.sd[n + k] = gx * dx, s.sd[2 * n + k] = gx * dy, s.sd[3 * n + k] = gyr[dx];
      q[k] = 0.5 * gx * dx * dx, q[n + k] = gx * dx * dy, q[2 * n + k] = 0.5 * gx * dy * dy;
    }
  }
  const double fm = Sum(s.f.data(), n) / n;
  for (double& v : s.f) v -= fm;
  s.df = std::sqrt(Dot(s.f.data(), s.f.data(), n));
  for (int a = 0; a < N; ++a) {
    const double* sa = s.sd.data() + a * n;
    s.sd_sum[a] = Sum(sa, n);
    s.sd_f[a] = Dot(sa, s.f.data(), n);
    for (int b = 0; b <= a; ++b) s.h(a, b) = s.h(b, a) = Dot(sa, s.sd.data() + b * n, n);
    if constexpr (N == 4) {
      for (int c = 0; c < 3; ++c) s.h_quadratic(a, c) = Dot(sa, q + c * n, n);
    }
  }
  return s;
}

// The right image's spline at the warped subset, in `g` (not zero-mean). `row` is a buffer for
// one row of the spline, wide enough for any plausible shape.
template <int N>
void SampleWarped(const BsplineImage& right, const internal::RowWarp& w, int x, int y, int r,
                  int right_x0, std::vector<double>& row, std::vector<double>& g) {
  int k = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const double base = x - right_x0;
    const double first = base + w.u + w.b * dy - w.a * r;  // dx = -r, affine part
    // The row's ends: of the affine row, or bounds of the quadratic one.
    const double spread = (w.a + std::abs(w.e * dy)) * r + 0.5 * std::abs(w.c) * r * r;
    const double lo = N == 4 ? std::min(first, first + 2 * r * w.a) : base + w.X(0, dy) - spread;
    const double hi = N == 4 ? std::max(first, first + 2 * r * w.a) : base + w.X(0, dy) + spread;
    const int x0 = static_cast<int>(std::floor(lo)) - 1;
    const int width =
        std::min(static_cast<int>(row.size()), static_cast<int>(std::floor(hi)) + 3 - x0);
    right.SampleRow(y + dy + w.v, x0, width, row.data());
    for (int dx = -r; dx <= r; ++dx, ++k) {
      const double xp = N == 4 ? first + w.a * (dx + r) : base + w.X(dx, dy);
      const int ix = static_cast<int>(std::floor(xp));
      g[k] = Interpolate1D(&row[ix - 1 - x0], xp - ix);
    }
  }
}

// One iteration's sums of the sampled subset g against the reference: its mean and norm about
// it, the ZNCC and the Gauss-Newton right-hand side sum sd (f - df / dg (g - mean)).
template <int N>
struct IterationSums {
  double dg = 0., zncc = 0.;
  Eigen::Matrix<double, N, 1> b;
};
template <int N>
IterationSums<N> SumsAgainst(const RowSubset<N>& s, const std::vector<double>& g) {
  const int n = static_cast<int>(g.size());
  IterationSums<N> out;
  const double mean = Sum(g.data(), n) / n;
  out.dg = std::sqrt(std::max(Dot(g.data(), g.data(), n) - n * mean * mean, 0.));
  if (out.dg < 1e-6) return out;
  const double scale = s.df / out.dg;
  for (int m = 0; m < N; ++m) {
    out.b[m] = s.sd_f[m] - scale * (Dot(s.sd.data() + m * n, g.data(), n) - mean * s.sd_sum[m]);
  }
  out.zncc = Dot(s.f.data(), g.data(), n) / (s.df * out.dg);  // f is zero-mean
  return out;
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
               double zncc, const internal::RowWarp& w, double noise, DicMatch& m) {
  using VecN = typename RowSubset<N>::VecN;
  m.zncc = zncc;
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
  IterationSums<N> sums;
  for (m.iterations = 1; m.iterations <= options_.max_iterations; ++m.iterations) {
    SampleWarped<N>(right_, w, x, y, r, right_x0_, row, g);
    sums = SumsAgainst<N>(s, g);
    if (sums.dg < 1e-6) return m;
    const VecN dp = -solver.solve(sums.b);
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
  FillMatch<N>(s, solver, sums.zncc, w, noise_, m);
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
