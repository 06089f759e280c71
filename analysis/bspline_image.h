// An image as a cubic B-spline (issue 18): the coefficients are prefiltered once (Unser's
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
  // The gradient at every pixel centre at once (CV_64F each), as ValueGradient gives it there.
  void PixelGradients(cv::Mat* gx, cv::Mat* gy) const;

 private:
  // The 4 x 4 coefficients around (ix, iy) need no mirroring.
  bool Inside(int ix, int iy) const {
    return ix >= 1 && iy >= 1 && ix + 2 < coeff_.cols && iy + 2 < coeff_.rows;
  }
  cv::Mat coeff_;  // CV_64F
};

// The image noise (standard deviation, grey levels) from the image itself: Immerkaer's
// estimator (a Laplacian-difference mask that cancels smooth structure), as DIC codes use for
// the matching uncertainty.
double EstimateNoiseSigma(const cv::Mat& image);

}  // namespace tubescope
