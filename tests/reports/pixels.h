// Pixel checks shared by the rendering tests.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdlib>

namespace tubescope::testing {

// Pixels of a BGR image within `tolerance` of the colour `rgb` in every channel.
inline int CountNear(const cv::Mat& bgr, const unsigned char rgb[3], int tolerance = 40) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[2] - rgb[0]) < tolerance && std::abs(p[1] - rgb[1]) < tolerance &&
          std::abs(p[0] - rgb[2]) < tolerance) {
        ++n;
      }
    }
  }
  return n;
}

}  // namespace tubescope::testing
