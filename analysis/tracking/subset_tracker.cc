#include "analysis/tracking/subset_tracker.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>

#include "core/util/simd.h"

namespace tubescope {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// The warp as a 3 x 3 matrix acting on (dx, dy, 1) relative to the reference centre.
Eigen::Matrix3d AsMatrix(const SubsetWarp& w) {
  Eigen::Matrix3d m;
  m << 1. + w.ux, w.uy, w.u, w.vx, 1. + w.vy, w.v, 0., 0., 1.;
  return m;
}

SubsetWarp FromMatrix(const Eigen::Matrix3d& m) {
  return {m(0, 2), m(1, 2), m(0, 0) - 1., m(0, 1), m(1, 0), m(1, 1) - 1.};
}

// The sums of one IC-GN iteration over a subset's n pixels: of the warped samples g, their
// squares, their products with the reference f and with each steepest-descent image.
struct Sums {
  double g = 0., gg = 0., fg = 0.;
  std::array<double, 6> sd_g{};
};

TUBESCOPE_SIMD_CLONES Sums SumOver(const double* f, const double* sd, const double* g, int n) {
  double sg = 0., sgg = 0., sfg = 0., b0 = 0., b1 = 0., b2 = 0., b3 = 0., b4 = 0., b5 = 0.;
#pragma omp simd reduction(+ : sg, sgg, sfg, b0, b1, b2, b3, b4, b5)
  for (int k = 0; k < n; ++k) {
    const double v = g[k];
    sg += v;
    sgg += v * v;
    sfg += f[k] * v;
    b0 += sd[k] * v;
    b1 += sd[n + k] * v;
    b2 += sd[2 * n + k] * v;
    b3 += sd[3 * n + k] * v;
    b4 += sd[4 * n + k] * v;
    b5 += sd[5 * n + k] * v;
  }
  return {sg, sgg, sfg, {b0, b1, b2, b3, b4, b5}};
}

}  // namespace

void TrackOptions::Check() const {
  options::ExpectInRange("subset_radius", subset_radius, 3, 50);
  options::ExpectInRange("max_iterations", max_iterations, 1, 1000);
  options::ExpectPositive("tolerance", tolerance);
  options::ExpectInRange("min_zncc", min_zncc, 0., 1.);
  options::ExpectPositive("max_update_px", max_update_px);
  options::ExpectNonNegative("min_contrast", min_contrast);
  options::ExpectInRange("prefilter_sigma_px", prefilter_sigma_px, 0., 5.);
  options::ExpectInRange("max_residual_ratio", max_residual_ratio, 0., 1000.);
}

std::string ToString(TrackStatus s) {
  switch (s) {
    case TrackStatus::kOk:
      return "ok";
    case TrackStatus::kOutside:
      return "outside the image";
    case TrackStatus::kFlat:
      return "too little contrast";
    case TrackStatus::kNotConverged:
      return "no convergence";
    case TrackStatus::kJump:
      return "jumped beyond the search";
    case TrackStatus::kLowCorrelation:
      return "low correlation";
    case TrackStatus::kDropped:
      return "dropped at a reference update";
    case TrackStatus::kChanged:
      return "pattern changed";
  }
  return "?";
}

namespace {

// `image` smoothed by a Gaussian of sigma_px (CV_32F), or itself for 0.
cv::Mat Prefiltered(const cv::Mat& image, double sigma_px) {
  if (sigma_px <= 0.) return image;
  cv::Mat f;
  image.convertTo(f, CV_32F);
  cv::GaussianBlur(f, f, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_REFLECT);
  return f;
}

// The share of white noise's variance a Gaussian of sigma_px keeps per pixel: the 2D kernel's
// sum of squares (1 for 0).
double KeptVariance(double sigma_px) {
  if (sigma_px <= 0.) return 1.;
  const int half = static_cast<int>(std::ceil(4. * sigma_px));
  double sum = 0., squares = 0.;
  for (int k = -half; k <= half; ++k) {
    const double g = std::exp(-0.5 * k * k / (sigma_px * sigma_px));
    sum += g;
    squares += g * g;
  }
  return std::pow(squares / (sum * sum), 2);
}

// Only the part of an image the subsets can touch is prepared (prefiltered, turned into spline
// coefficients), with this guard band around it: the spline prefilter's mirrored edge changes
// the coefficients by 0.268^d of the edge's grey levels d px inside (below 1e-6 grey levels
// here), the Gaussian's by nothing beyond 4 sigma; so a match is the whole image's.
constexpr int kGuardPx = 16;

// `region` grown by the guard band and cut to an image of `size` (the whole image for an
// empty region).
cv::Rect Guarded(const cv::Rect& region, const cv::Size& size) {
  const cv::Rect all(0, 0, size.width, size.height);
  if (region.empty()) return all;
  return cv::Rect(region.x - kGuardPx, region.y - kGuardPx, region.width + 2 * kGuardPx,
                  region.height + 2 * kGuardPx) &
         all;
}

// The bounding box of the subsets of radius r around `centres`.
cv::Rect SubsetsBox(const std::vector<cv::Point>& centres, int r) {
  if (centres.empty()) return {};
  cv::Rect box(centres[0], centres[0]);
  for (const cv::Point& c : centres) box |= cv::Rect(c.x - r, c.y - r, 2 * r + 1, 2 * r + 1);
  return box;
}

}  // namespace

ReferenceSubsets::ReferenceSubsets(const cv::Mat& image, std::vector<cv::Point> centres,
                                   const TrackOptions& options)
    : centres_(std::move(centres)), options_(options) {
  options_.Check();
  const cv::Rect crop = Guarded(SubsetsBox(centres_, options_.subset_radius), image.size());
  const cv::Point o = crop.tl();
  const cv::Mat reference = Prefiltered(image(crop), options_.prefilter_sigma_px);
  cv::Mat f64, gx, gy;
  reference.convertTo(f64, CV_64F);
  SplinePixelGradients(reference, &gx, &gy);  // as the reference's spline gives them
  // The matching covariance with filtered noise: H^-1 (J^T C J) H^-1 sigma_n^2, C = G * G the
  // filtered noise's correlation, so C J is the gradient of the image filtered by a Gaussian
  // of sqrt(3) sigma (the raw image's gradients for no filter: C = I).
  const double sigma = options_.prefilter_sigma_px;
  cv::Mat cx, cy;
  if (sigma > 0.) {
    SplinePixelGradients(Prefiltered(image(crop), std::sqrt(3.) * sigma), &cx, &cy);
  } else {
    cx = gx;  // read only
    cy = gy;
  }
  noise_ = EstimateNoiseSigma(image);  // the raw image's, all of it
  kept_variance_ = KeptVariance(sigma);
  const int r = options_.subset_radius, n = (2 * r + 1) * (2 * r + 1);
  subsets_.resize(centres_.size());
  for (std::size_t i = 0; i < centres_.size(); ++i) {
    const cv::Point c = centres_[i];
    Subset& s = subsets_[i];
    if (c.x - r < 0 || c.y - r < 0 || c.x + r >= image.cols || c.y + r >= image.rows) {
      continue;  // kOutside
    }
    const int x0 = c.x - o.x, y0 = c.y - o.y;  // in the prepared part
    s.f.resize(n);
    s.sd.resize(6 * n);
    double mean = 0.;
    for (int dy = -r, k = 0; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++k) mean += s.f[k] = f64.at<double>(y0 + dy, x0 + dx);
    }
    mean /= n;
    Matrix6 H = Matrix6::Zero(), JCJ = Matrix6::Zero();
    double ss = 0.;
    for (int dy = -r, k = 0; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++k) {
        s.f[k] -= mean;
        ss += s.f[k] * s.f[k];
        const double fx = gx.at<double>(y0 + dy, x0 + dx), fy = gy.at<double>(y0 + dy, x0 + dx);
        const Vector6 j(fx, fx * dx, fx * dy, fy, fy * dx, fy * dy);
        for (int m = 0; m < 6; ++m) s.sd[m * n + k] = j[m];
        H.noalias() += j * j.transpose();
        const double qx = cx.at<double>(y0 + dy, x0 + dx), qy = cy.at<double>(y0 + dy, x0 + dx);
        const Vector6 q(qx, qx * dx, qx * dy, qy, qy * dx, qy * dy);
        JCJ.noalias() += j * q.transpose();
      }
    }
    s.f_norm = std::sqrt(ss);
    for (int m = 0; m < 6; ++m) {
      for (int k = 0; k < n; ++k) {
        s.sd_f[m] += s.sd[m * n + k] * s.f[k];
        s.sd_sum[m] += s.sd[m * n + k];
      }
    }
    if (std::sqrt(ss / n) < options_.min_contrast) {
      s.status = TrackStatus::kFlat;
      continue;
    }
    const Matrix6 h_inv = H.inverse();
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(s.h_inv.data()) = h_inv;
    const Matrix6 cov = h_inv * (0.5 * (JCJ + JCJ.transpose())) * h_inv;
    s.var_u = std::max(cov(0, 0), 0.);
    s.var_v = std::max(cov(3, 3), 0.);
    s.status = TrackStatus::kOk;
  }
}

SubsetTracker::SubsetTracker(const ReferenceSubsets& reference, const cv::Mat& image,
                             bool residual_limit, const cv::Rect& region)
    : reference_(reference),
      origin_(Guarded(region, image.size()).tl()),
      image_f_(Prefiltered(image(Guarded(region, image.size())),
                           reference.options().prefilter_sigma_px)),
      image_(image_f_),
      residual_limit_(residual_limit) {
  if (image_f_.depth() != CV_32F) image_f_.convertTo(image_f_, CV_32F);  // raw images
  noise_ = 0.5 * (reference.noise_sigma() + EstimateNoiseSigma(image));  // all of it
}

TrackedPoint SubsetTracker::Track(std::size_t i, const SubsetWarp& start) const {
  const ReferenceSubsets::Subset& s = reference_.subsets_.at(i);
  const TrackOptions& o = reference_.options_;
  TrackedPoint out;
  out.warp = start;
  out.status = s.status;
  if (s.status != TrackStatus::kOk) return out;
  const int r = o.subset_radius, n = (2 * r + 1) * (2 * r + 1);
  const cv::Point c = reference_.centre(i);
  const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> h_inv(s.h_inv.data());
  thread_local std::vector<double> g;
  g.resize(n);
  Eigen::Matrix3d W = AsMatrix(start);
  out.status = TrackStatus::kNotConverged;
  for (int it = 1; it <= o.max_iterations; ++it) {
    const double A[4] = {W(0, 0), W(0, 1), W(1, 0), W(1, 1)};
    const double x = c.x + W(0, 2) - origin_.x, y = c.y + W(1, 2) - origin_.y;
    if (!(x - 2. * r > 1. && y - 2. * r > 1. && x + 2. * r < image_.cols() - 3. &&
          y + 2. * r < image_.rows() - 3.)) {
      out.status = TrackStatus::kOutside;
      break;
    }
    image_.SampleAffine(x, y, A, r, g.data());
    const Sums sums = SumOver(s.f.data(), s.sd.data(), g.data(), n);
    const double mean = sums.g / n;
    const double gg = std::max(sums.gg - n * mean * mean, 0.);
    const double g_norm = std::sqrt(gg), scale = s.f_norm / std::max(g_norm, 1e-12);
    // The residual e = f - scale (g - mean) summed against the steepest-descent images, and
    // its ZNSSD (f is zero-mean): sum e^2 = ff - 2 scale sum f g + scale^2 gg.
    Vector6 b;
    for (int m = 0; m < 6; ++m) b[m] = s.sd_f[m] - scale * (sums.sd_g[m] - mean * s.sd_sum[m]);
    const double ff = s.f_norm * s.f_norm;
    const double znssd = std::max(ff - 2. * scale * sums.fg + scale * scale * gg, 0.);
    out.zncc = 1. - 0.5 * znssd / ff;
    out.iterations = it;
    const Vector6 d = -(h_inv * b);
    Eigen::Matrix3d D;
    D << 1. + d[1], d[2], d[0], d[4], 1. + d[5], d[3], 0., 0., 1.;
    W = W * D.inverse();
    const double move = std::sqrt(d[0] * d[0] + d[3] * d[3]) +
                        r * (std::abs(d[1]) + std::abs(d[2]) + std::abs(d[4]) + std::abs(d[5]));
    const SubsetWarp w = FromMatrix(W);
    if (std::abs(w.ux) > 0.5 || std::abs(w.uy) > 0.5 || std::abs(w.vx) > 0.5 ||
        std::abs(w.vy) > 0.5) {
      break;  // folded or grazing: kNotConverged
    }
    if (move < o.tolerance) {
      out.status = TrackStatus::kOk;
      break;
    }
  }
  out.warp = FromMatrix(W);
  if (out.status != TrackStatus::kOk) return out;
  if (std::hypot(out.warp.u - start.u, out.warp.v - start.v) > o.max_update_px) {
    out.status = TrackStatus::kJump;
  } else if (out.zncc < o.min_zncc) {
    out.status = TrackStatus::kLowCorrelation;
  }
  // The residual beyond what both images' filtered noise explains (a changed pattern: flaking
  // paint, a shadow) inflates the sigma by the ratio.
  const double expected = 2. * (n - 6) * noise_ * noise_ * reference_.kept_variance_;
  const double residual = 2. * (1. - out.zncc) * s.f_norm * s.f_norm;  // the ZNSSD
  const double inflation = expected > 0. ? std::sqrt(std::max(1., residual / expected)) : 1.;
  if (out.ok() && residual_limit_ && o.max_residual_ratio > 0. &&
      inflation > o.max_residual_ratio) {
    out.status = TrackStatus::kChanged;
  }
  out.sigma_u_px = std::sqrt(2. * s.var_u) * noise_ * inflation;
  out.sigma_v_px = std::sqrt(2. * s.var_v) * noise_ * inflation;
  return out;
}

TrackedPoint SubsetTracker::Track(std::size_t i, const SubsetWarp& start, int search_px) const {
  const TrackedPoint p = Track(i, start);
  if (p.ok() || search_px <= 0 || reference_.usable(i) != TrackStatus::kOk) return p;
  const std::optional<SubsetWarp> found = Search(i, start, search_px);
  if (!found) return p;
  TrackedPoint q = Track(i, *found);
  q.iterations += p.iterations;
  q.searched = true;
  return q;
}

TrackedPoint SubsetTracker::Find(std::size_t i, const SubsetWarp& start, int search_px) const {
  const std::optional<SubsetWarp> found = search_px > 0 && reference_.usable(i) == TrackStatus::kOk
                                              ? Search(i, start, search_px)
                                              : std::nullopt;
  TrackedPoint p = Track(i, found ? *found : start);
  p.searched = found.has_value();
  return p;
}

std::optional<SubsetWarp> SubsetTracker::Search(std::size_t i, const SubsetWarp& start,
                                                int radius) const {
  const ReferenceSubsets::Subset& s = reference_.subsets_.at(i);
  const int r = reference_.options_.subset_radius, w = 2 * r + 1;
  cv::Mat patch(w, w, CV_32F);
  for (int k = 0; k < w * w; ++k) patch.at<float>(k / w, k % w) = static_cast<float>(s.f[k]);
  const cv::Point c = reference_.centre(i);
  const int x0 = static_cast<int>(std::lround(c.x + start.u)) - radius - r - origin_.x;
  const int y0 = static_cast<int>(std::lround(c.y + start.v)) - radius - r - origin_.y;
  const cv::Rect window(x0, y0, w + 2 * radius, w + 2 * radius);
  if ((window & cv::Rect(0, 0, image_f_.cols, image_f_.rows)) != window) return std::nullopt;
  cv::Mat score;
  cv::matchTemplate(image_f_(window), patch, score, cv::TM_CCOEFF_NORMED);
  cv::Point best;
  cv::minMaxLoc(score, nullptr, nullptr, nullptr, &best);
  SubsetWarp found = start;
  found.u = x0 + origin_.x + best.x + r - c.x;
  found.v = y0 + origin_.y + best.y + r - c.y;
  return found;
}

}  // namespace tubescope
