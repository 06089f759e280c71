// An image as a cubic B-spline: the coefficients are prefiltered once (Unser's
// recursive filter, mirror boundaries), then the spline interpolates the image exactly at
// the pixel centres and gives value and gradient anywhere, continuously differentiable.
// Digital image correlation samples images this way: bilinear or 16-bit fixed-point
// remapping biases sub-pixel positions towards pixel centres (pixel locking).
#pragma once

#include <opencv2/core/mat.hpp>

namespace tubescope {

class BsplineImage {
 public:
  BsplineImage() = default;
  explicit BsplineImage(const cv::Mat& image);  // one channel, any depth
  int cols() const { return coeff_.cols; }
  int rows() const { return coeff_.rows; }
  // Value at (x, y) (pixel centres at integers); out of the image: mirrored.
  double Value(double x, double y) const;
  // Value and gradient (d/dx, d/dy).
  double ValueGradient(double x, double y, double* gx, double* gy) const;
  // The spline along row y (any real y) at the columns x0 .. x0 + n - 1: the coefficients
  // interpolated vertically only, out[k] = sum_j B(y - j) c(j, x0 + k). Along that row the
  // image is then the 1D spline of out: Value(x, y) = Interpolate1D(out + floor(x) - 1 - x0,
  // x - floor(x)) for 1 <= floor(x) - x0 <= n - 3. DIC subsets whose rows stay rows (rectified
  // pairs) are interpolated this way at a quarter of the cost of Value per pixel.
  void SampleRow(double y, int x0, int n, double* out) const;
  // The spline at the (2r + 1)^2 points (x, y) + A (dx, dy), dx and dy from -r to r, row by
  // row (dy outer) into out: an affine DIC subset's samples, as Value gives them.
  void SampleAffine(double x, double y, const double A[4], int r, double* out) const;
  // The spline's coefficients (CV_32F, the image's size; prefiltered in double).
  const cv::Mat& coefficients() const { return coeff_; }

 private:
  // The 4 x 4 coefficients around (ix, iy) need no mirroring.
  bool Inside(int ix, int iy) const {
    return ix >= 1 && iy >= 1 && ix + 2 < coeff_.cols && iy + 2 < coeff_.rows;
  }
  cv::Mat coeff_;  // CV_32F: exact to float rounding (~1e-5 grey levels)
};

// The gradient of `image`'s cubic B-spline at every pixel centre (of `depth`, CV_64F or CV_32F;
// computed in double either way, with buffers of a row and a strip of columns), as
// BsplineImage(image).ValueGradient gives it there, without the 2D prefilter: at a knot the
// interpolation across a direction is the identity, so each component is the 1D spline's
// derivative along its own direction.
void SplinePixelGradients(const cv::Mat& image, cv::Mat* gx, cv::Mat* gy, int depth = CV_64F);

// The cubic B-spline through four consecutive coefficients c[0..3] at c[1] + t (0 <= t < 1).
inline double Interpolate1D(const double* c, double t) {
  const double s = 1. - t, t2 = t * t, t3 = t2 * t;
  return (s * s * s * c[0] + (3. * t3 - 6. * t2 + 4.) * c[1] +
          (-3. * t3 + 3. * t2 + 3. * t + 1.) * c[2] + t3 * c[3]) *
         (1. / 6.);
}

// The image noise (standard deviation, grey levels) from the image itself: Immerkaer's
// estimator (a Laplacian-difference mask that cancels smooth structure), as DIC codes use for
// the matching uncertainty.
double EstimateNoiseSigma(const cv::Mat& image);

}  // namespace tubescope
