// Charts (VTK charts, offscreen; VTK stays in chart.cc): several named series against a common
// x axis, each in its own colour and style (line, markers or bars; bar series sharing x values
// are drawn side by side), with a legend and axis titles; rendered to an image and, on
// request, to SVG from the same scene (vtkSVGExporter: vector lines and text, for papers).
// Needs an X display (xvfb-run), as the deformation rendering.
#pragma once

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <string>
#include <vector>
#include "core/util/options.h"

namespace tubescope {

// kBand: the area between y (lower) and y_upper, translucent (e.g. +-2 sigma about a curve);
// put it before the curve it surrounds.
enum class ChartStyle { kLine, kMarkers, kBars, kBand };

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  unsigned char rgb[3] = {0, 0, 0};
  ChartStyle style = ChartStyle::kLine;  // kMarkers: points only (e.g. laser readings)
  std::vector<double> y_upper;           // kBand only: as long as y
};

struct ChartOptions {
  std::string title, x_title, y_title;
  int width = 900, height = 500;
  // Categorical x axis: series' x are 1..N, the ticks are labelled with these names.
  std::vector<std::string> x_categories;

  void Check() const;  // throws OptionError naming the field
};

// BGR image; with `svg` set, the same chart is also written there as SVG (atomically).
// Throws Error when a series' x and y differ in length or no series has a point.
cv::Mat RenderChart(const std::vector<ChartSeries>& series, const ChartOptions& options,
                    const std::filesystem::path& svg = {});

// A series of the points where both x and y are finite (NaN: no value there).
ChartSeries SeriesOf(const std::string& name, const std::vector<double>& x,
                     const std::vector<double>& y, const unsigned char rgb[3],
                     ChartStyle style = ChartStyle::kLine);

// Colours used for the paper's three curves (Fig. 20): uncorrected, corrected, laser.
constexpr unsigned char kUncorrectedRgb[3] = {230, 120, 20};  // orange
constexpr unsigned char kCorrectedRgb[3] = {30, 100, 220};    // blue
constexpr unsigned char kLaserRgb[3] = {20, 160, 60};         // green

}  // namespace tubescope
