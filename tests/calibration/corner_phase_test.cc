// Sub-pixel corner detection on sharp images: a chessboard rendered at 16x and averaged down
// (each pixel integrates the light over its area, no lens blur) at 8 sub-pixel offsets. Where an
// edge spans one pixel, cornerSubPix's answer depends on where the corner falls inside its pixel
// (a systematic error the same for every corner of a column, which independent-noise
// covariances do not describe); DetectionOptions::subpix_smoothing_px removes most of it.
// Measured when written: 0.057 px without, 0.016 px with 1.5 px (0.035 / 0.025 / 0.012 / 0.011
// with 0.7 / 1.0 / 2.0 / 2.5 px).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "calibration/board_detection.h"
#include "core/record/board_layout.h"

namespace tubescope {
namespace {

constexpr int kScale = 16;
const Board kBoard{BoardType::kChessboard, 9, 6, 25.};

// The board's squares `square` px wide, slightly sheared (so that corners fall at all phases
// within one image), the first inner corner at (x0, y0) px; and the true corners.
cv::Mat Render(double x0, double y0, double square, std::vector<cv::Point2d>* corners) {
  const cv::Size size(640, 480);
  cv::Mat hi(size.height * kScale, size.width * kScale, CV_8U, cv::Scalar(220));
  const auto at = [&](double i, double j) {  // board coordinates (squares) -> low-res px
    return cv::Point2d(x0 + square * (i + 0.03 * j), y0 + square * (j - 0.02 * i));
  };
  for (int j = -1; j < kBoard.rows; ++j) {
    for (int i = -1; i < kBoard.cols; ++i) {
      if ((i + j) % 2 != 0) continue;
      std::vector<cv::Point> poly;
      for (const auto& [a, b] : {std::pair{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}) {
        const cv::Point2d p = at(a, b);
        // Pixel centres are integers in both images: low-res p is (p + 0.5) * scale - 0.5 at
        // the fine scale (8 fractional bits).
        const auto fine = [](double c) {
          return static_cast<int>(std::lround(((c + 0.5) * kScale - 0.5) * 256));
        };
        poly.emplace_back(fine(p.x), fine(p.y));
      }
      cv::fillConvexPoly(hi, poly, cv::Scalar(30), cv::LINE_8, 8);
    }
  }
  corners->clear();
  for (int j = 0; j < kBoard.rows; ++j) {
    for (int i = 0; i < kBoard.cols; ++i) corners->push_back(at(i, j));
  }
  cv::Mat low;
  cv::resize(hi, low, size, 0, 0, cv::INTER_AREA);
  return low;
}

// The RMS detection error (px, per axis) over 8 sub-pixel offsets.
double DetectionRms(const DetectionOptions& o) {
  double sum2 = 0.;
  int n = 0;
  for (int k = 0; k < 8; ++k) {
    std::vector<cv::Point2d> truth;
    const cv::Mat img = Render(150. + k / 8., 120. + k / 8., 38.3, &truth);
    const Detection d = DetectBoard(img, kBoard, o);
    EXPECT_TRUE(d.ok) << d.message;
    if (!d.ok) continue;
    EXPECT_EQ(d.points.size(), truth.size());
    for (const cv::Point2f& q : d.points) {  // each against its true corner (the nearest)
      double best = 1e18;
      for (const cv::Point2d& t : truth) best = std::min(best, std::pow(q.x - t.x, 2) + std::pow(q.y - t.y, 2));
      sum2 += best;
      n += 2;
    }
  }
  return n ? std::sqrt(sum2 / n) : 1e9;
}

TEST(CornerPhase, SmoothingRemovesThePixelPhaseBiasOfSharpCorners) {
  DetectionOptions sharp;
  sharp.subpix_smoothing_px = 0.;
  const DetectionOptions smoothed;  // the default
  const double a = DetectionRms(sharp), b = DetectionRms(smoothed);

  std::printf("corner error RMS on sharp, pixel-integrated images: %.4f px without smoothing, "
              "%.4f px with %.1f px\n", a, b, smoothed.subpix_smoothing_px);
  EXPECT_GT(smoothed.subpix_smoothing_px, 0.);
  EXPECT_LT(b, 0.5 * a);
  EXPECT_LT(b, 0.02);
}

}  // namespace
}  // namespace tubescope
