// Line charts (VTK charts, offscreen; VTK stays in chart.cc): several named series against a
// common x axis, each in its own colour, with a legend and axis titles; rendered to an image.
// Needs an X display (xvfb-run), as the deformation rendering.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace tubescope {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  unsigned char rgb[3] = {0, 0, 0};
  bool markers = false;  // points only (e.g. laser readings) instead of a line
};

struct ChartOptions {
  std::string title, x_title, y_title;
  int width = 900, height = 500;
};

// BGR image. Throws Error when a series' x and y differ in length or no series has a point.
cv::Mat RenderChart(const std::vector<ChartSeries>& series, const ChartOptions& options);

// Colours used for the paper's three curves (Fig. 20): uncorrected, corrected, laser.
constexpr unsigned char kUncorrectedRgb[3] = {230, 120, 20};  // orange
constexpr unsigned char kCorrectedRgb[3] = {30, 100, 220};    // blue
constexpr unsigned char kLaserRgb[3] = {20, 160, 60};         // green

}  // namespace tubescope
