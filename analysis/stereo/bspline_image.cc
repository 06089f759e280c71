#include "analysis/stereo/bspline_image.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr double kPole = -0.26794919243112270;  // sqrt(3) - 2

// In-place cubic B-spline prefilter of one line (mirror-symmetric boundaries).
void Prefilter(double* c, int n, int stride) {
  if (n < 2) return;
  const double z = kPole, lambda = (1. - z) * (1. - 1. / z);
  for (int k = 0; k < n; ++k) c[k * stride] *= lambda;
  // Causal initialisation, truncated where z^k is negligible.
  const int horizon = std::min(n, 30);
  double sum = c[0], zn = z;
  for (int k = 1; k < horizon; ++k) {
    sum += zn * c[k * stride];
    zn *= z;
  }
  c[0] = sum;
  for (int k = 1; k < n; ++k) c[k * stride] += z * c[(k - 1) * stride];
  c[(n - 1) * stride] = (z / (z * z - 1.)) * (z * c[(n - 2) * stride] + c[(n - 1) * stride]);
  for (int k = n - 2; k >= 0; --k) c[k * stride] = z * (c[(k + 1) * stride] - c[k * stride]);
}

// The same filter down every column at once, row by row (cache-friendly, vectorizable).
void PrefilterColumns(cv::Mat& c) {
  const int n = c.rows, w = c.cols;
  if (n < 2) return;
  const double z = kPole, lambda = (1. - z) * (1. - 1. / z);
  auto row = [&](int k) { return c.ptr<double>(k); };
  for (int k = 0; k < n; ++k) {
    double* a = row(k);
    for (int x = 0; x < w; ++x) a[x] *= lambda;
  }
  const int horizon = std::min(n, 30);
  std::vector<double> sum(row(0), row(0) + w);
  double zn = z;
  for (int k = 1; k < horizon; ++k, zn *= z) {
    const double* a = row(k);
    for (int x = 0; x < w; ++x) sum[x] += zn * a[x];
  }
  std::copy(sum.begin(), sum.end(), row(0));
  for (int k = 1; k < n; ++k) {
    double* a = row(k);
    const double* b = row(k - 1);
    for (int x = 0; x < w; ++x) a[x] += z * b[x];
  }
  {
    double* a = row(n - 1);
    const double* b = row(n - 2);
    for (int x = 0; x < w; ++x) a[x] = (z / (z * z - 1.)) * (z * b[x] + a[x]);
  }
  for (int k = n - 2; k >= 0; --k) {
    double* a = row(k);
    const double* b = row(k + 1);
    for (int x = 0; x < w; ++x) a[x] = z * (b[x] - a[x]);
  }
}

int Mirror(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * n - 2;
  i = std::abs(i) % period;
  return i < n ? i : period - i;
}

void Weights(double t, double w[4], double dw[4]) {
  const double t2 = t * t, t3 = t2 * t, s = 1. - t;
  w[0] = s * s * s / 6.;
  w[1] = (3. * t3 - 6. * t2 + 4.) / 6.;
  w[2] = (-3. * t3 + 3. * t2 + 3. * t + 1.) / 6.;
  w[3] = t3 / 6.;
  if (dw) {
    dw[0] = -0.5 * s * s;
    dw[1] = 1.5 * t2 - 2. * t;
    dw[2] = -1.5 * t2 + t + 0.5;
    dw[3] = 0.5 * t2;
  }
}

// Weights() for n fractions t at once, tap by tap: w[j * n + k] (a loop that vectorizes).
void CubicWeights(const double* t, int n, double* w) {
  for (int k = 0; k < n; ++k) {
    const double a = t[k], a2 = a * a, a3 = a2 * a, s = 1. - a;
    w[k] = s * s * s * (1. / 6.);
    w[n + k] = (3. * a3 - 6. * a2 + 4.) * (1. / 6.);
    w[2 * n + k] = (-3. * a3 + 3. * a2 + 3. * a + 1.) * (1. / 6.);
    w[3 * n + k] = a3 * (1. / 6.);
  }
}

}  // namespace

BsplineImage::BsplineImage(const cv::Mat& image) {
  if (image.empty() || image.channels() != 1) {
    throw Error("BsplineImage: expected a non-empty one-channel image");
  }
  cv::Mat c;  // prefiltered in double, stored in float
  image.convertTo(c, CV_64F);
  for (int r = 0; r < c.rows; ++r) Prefilter(c.ptr<double>(r), c.cols, 1);
  PrefilterColumns(c);
  c.convertTo(coeff_, CV_32F);
}

namespace {
// Far outside (or not a number): clamped to a band around the image, where the mirrored
// spline is still defined (a diverging warp must not overflow the index arithmetic).
double Clamp(double v, int n) {
  return std::isfinite(v) ? std::clamp(v, -static_cast<double>(n), 2. * n) : 0.;
}
}  // namespace

double BsplineImage::Value(double x, double y) const {
  x = Clamp(x, coeff_.cols);
  y = Clamp(y, coeff_.rows);
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  double wx[4], wy[4];
  Weights(x - ix, wx, nullptr);
  Weights(y - iy, wy, nullptr);
  double v = 0.;
  if (Inside(ix, iy)) {  // the common case: no mirroring
    for (int j = 0; j < 4; ++j) {
      const float* c = coeff_.ptr<float>(iy - 1 + j) + ix - 1;
      v += wy[j] * (wx[0] * c[0] + wx[1] * c[1] + wx[2] * c[2] + wx[3] * c[3]);
    }
    return v;
  }
  for (int j = 0; j < 4; ++j) {
    const float* row = coeff_.ptr<float>(Mirror(iy - 1 + j, coeff_.rows));
    double s = 0.;
    for (int i = 0; i < 4; ++i) s += wx[i] * row[Mirror(ix - 1 + i, coeff_.cols)];
    v += wy[j] * s;
  }
  return v;
}

double BsplineImage::ValueGradient(double x, double y, double* gx, double* gy) const {
  x = Clamp(x, coeff_.cols);
  y = Clamp(y, coeff_.rows);
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  double wx[4], wy[4], dx[4], dy[4];
  Weights(x - ix, wx, dx);
  Weights(y - iy, wy, dy);
  double v = 0., vx = 0., vy = 0.;
  const bool inside = Inside(ix, iy);
  for (int j = 0; j < 4; ++j) {
    const float* row = coeff_.ptr<float>(inside ? iy - 1 + j : Mirror(iy - 1 + j, coeff_.rows));
    double s = 0., sx = 0.;
    for (int i = 0; i < 4; ++i) {
      const double c = row[inside ? ix - 1 + i : Mirror(ix - 1 + i, coeff_.cols)];
      s += wx[i] * c;
      sx += dx[i] * c;
    }
    v += wy[j] * s;
    vx += wy[j] * sx;
    vy += dy[j] * s;
  }
  *gx = vx;
  *gy = vy;
  return v;
}

void BsplineImage::SampleRow(double y, int x0, int n, double* out) const {
  y = Clamp(y, coeff_.rows);
  const int iy = static_cast<int>(std::floor(y));
  double wy[4];
  Weights(y - iy, wy, nullptr);
  const float* c[4];
  for (int j = 0; j < 4; ++j) c[j] = coeff_.ptr<float>(Mirror(iy - 1 + j, coeff_.rows));
  const bool inside = x0 >= 0 && x0 + n <= coeff_.cols;
  for (int k = 0; k < n; ++k) {
    const int x = inside ? x0 + k : Mirror(x0 + k, coeff_.cols);
    out[k] = wy[0] * c[0][x] + wy[1] * c[1][x] + wy[2] * c[2][x] + wy[3] * c[3][x];
  }
}

void BsplineImage::SampleAffine(double x, double y, const double A[4], int r, double* out) const {
  // Inside when the subset's four corners are (the samples lie within their convex hull).
  bool inside = true;
  for (int cy = -r; cy <= r; cy += 2 * r) {
    for (int cx = -r; cx <= r; cx += 2 * r) {
      const double px = x + A[0] * cx + A[1] * cy, py = y + A[2] * cx + A[3] * cy;
      inside = inside && std::isfinite(px + py) && px >= 1. && py >= 1. && px < coeff_.cols - 3. &&
               py < coeff_.rows - 3.;
    }
  }
  const int w = 2 * r + 1, n = w * w;
  if (!inside) {
    for (int dy = -r, k = 0; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++k) {
        out[k] = Value(x + A[0] * dx + A[1] * dy, y + A[2] * dx + A[3] * dy);
      }
    }
    return;
  }
  // In passes over all samples (positions, then weights, then the 4 x 4 taps) so that the
  // first two vectorize; the weights stored by tap (w[t * n + k]).
  thread_local std::vector<double> buffer;
  thread_local std::vector<int> index;
  buffer.resize(static_cast<std::size_t>(10 * n));
  index.resize(static_cast<std::size_t>(n));
  double* tx = buffer.data();
  double* ty = tx + n;
  double* wx = ty + n;
  double* wy = wx + 4 * n;
  for (int dy = -r, k = 0; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx, ++k) {
      tx[k] = x + A[0] * dx + A[1] * dy;
      ty[k] = y + A[2] * dx + A[3] * dy;
    }
  }
  const int stride = static_cast<int>(coeff_.step1());
  for (int k = 0; k < n; ++k) {
    const int ix = static_cast<int>(tx[k]), iy = static_cast<int>(ty[k]);  // >= 1: floor
    index[k] = (iy - 1) * stride + ix - 1;
    tx[k] -= ix;
    ty[k] -= iy;
  }
  CubicWeights(tx, n, wx);
  CubicWeights(ty, n, wy);
  const float* base = coeff_.ptr<float>(0);
  for (int k = 0; k < n; ++k) {
    const float* c = base + index[k];
    double v = 0.;
    for (int j = 0; j < 4; ++j, c += stride) {
      v += wy[j * n + k] *
           (wx[k] * c[0] + wx[n + k] * c[1] + wx[2 * n + k] * c[2] + wx[3 * n + k] * c[3]);
    }
    out[k] = v;
  }
}

namespace {

// Writes one row of gradient values (double) into row y of `out` (CV_64F or CV_32F).
void StoreRow(const double* v, int w, cv::Mat& out, int y, int x0 = 0) {
  if (out.depth() == CV_64F) {
    std::copy(v, v + w, out.ptr<double>(y) + x0);
  } else {
    float* o = out.ptr<float>(y) + x0;
    for (int x = 0; x < w; ++x) o[x] = static_cast<float>(v[x]);
  }
}

}  // namespace

void SplinePixelGradients(const cv::Mat& image, cv::Mat* gx, cv::Mat* gy, int depth) {
  if (image.empty() || image.channels() != 1) {
    throw Error("SplinePixelGradients: expected a non-empty one-channel image");
  }
  if (depth != CV_64F && depth != CV_32F) {
    throw Error("SplinePixelGradients: expected CV_64F or CV_32F gradients");
  }
  // The derivative of the 1D spline at a knot: (c[i + 1] - c[i - 1]) / 2 of its coefficients,
  // computed in double a row (x) or a strip of columns (y) at a time.
  const int w = image.cols, h = image.rows;
  gx->create(h, w, depth);
  gy->create(h, w, depth);
  cv::Mat row(1, w, CV_64F);
  std::vector<double> out(static_cast<std::size_t>(w));
  for (int y = 0; y < h; ++y) {
    image.row(y).convertTo(row, CV_64F);
    Prefilter(row.ptr<double>(), w, 1);
    const double* c = row.ptr<double>();
    for (int x = 1; x + 1 < w; ++x) out[x] = 0.5 * (c[x + 1] - c[x - 1]);
    out[0] = out[w - 1] = 0.;  // mirrored: c[-1] = c[1], c[w] = c[w - 2]
    StoreRow(out.data(), w, *gx, y);
  }
  constexpr int kStrip = 64;
  cv::Mat strip;
  for (int x0 = 0; x0 < w; x0 += kStrip) {
    const int sw = std::min(kStrip, w - x0);
    image(cv::Rect(x0, 0, sw, h)).convertTo(strip, CV_64F);
    PrefilterColumns(strip);
    for (int y = 0; y < h; ++y) {
      const double* up = strip.ptr<double>(Mirror(y - 1, h));
      const double* down = strip.ptr<double>(Mirror(y + 1, h));
      for (int x = 0; x < sw; ++x) out[x] = 0.5 * (down[x] - up[x]);
      StoreRow(out.data(), sw, *gy, y, x0);
    }
  }
}

namespace {
// sum |I * M| over the inner pixels of an 8-bit image, in integers: each response is an integer
// of at most 16 x 255, so this is exactly the sum the float filter gives, at a fraction of its
// cost (no conversion, no second image).
double MaskSum8(const cv::Mat& image) {
  const int w = image.cols;
  double total = 0.;
  for (int y = 1; y + 1 < image.rows; ++y) {
    const std::uint8_t* a = image.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* b = image.ptr<std::uint8_t>(y);
    const std::uint8_t* c = image.ptr<std::uint8_t>(y + 1);
    std::int64_t row = 0;
    for (int x = 1; x + 1 < w; ++x) {
      const int top = a[x - 1] - 2 * a[x] + a[x + 1];
      const int mid = b[x - 1] - 2 * b[x] + b[x + 1];
      const int bottom = c[x - 1] - 2 * c[x] + c[x + 1];
      row += std::abs(top - 2 * mid + bottom);
    }
    total += static_cast<double>(row);
  }
  return total;
}
}  // namespace

double EstimateNoiseSigma(const cv::Mat& image) {
  // Immerkaer (1996): sigma = sqrt(pi / 2) / (6 (W - 2)(H - 2)) * sum |I * M|,
  // M = [1 -2 1; -2 4 -2; 1 -2 1] = [1 -2 1]^T [1 -2 1] (applied separably).
  if (image.rows < 3 || image.cols < 3) return 0.;
  if (image.type() == CV_8UC1) {
    const double inner = static_cast<double>(image.rows - 2) * (image.cols - 2);
    return std::sqrt(M_PI / 2.) / (6. * inner) * MaskSum8(image);
  }
  cv::Mat f;
  image.convertTo(f, CV_32F);
  const cv::Mat k = (cv::Mat_<float>(3, 1) << 1.f, -2.f, 1.f);
  cv::Mat r;
  cv::sepFilter2D(f, r, CV_32F, k, k, cv::Point(-1, -1), 0., cv::BORDER_REFLECT);
  const cv::Mat inner = r(cv::Rect(1, 1, r.cols - 2, r.rows - 2));
  return std::sqrt(M_PI / 2.) / (6. * inner.total()) * cv::norm(inner, cv::NORM_L1);
}

}  // namespace tubescope
