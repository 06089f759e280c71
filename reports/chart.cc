#include "reports/chart.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotBar.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSVGExporter.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "reports/display.h"
#include "reports/vtk_capture.h"

namespace tubescope {

void ChartOptions::Check() const {
  options::ExpectInRange("width", width, 64, 16384);
  options::ExpectInRange("height", height, 64, 16384);
}

namespace {

// Category labels at x = 1, 2, ... on the bottom axis.
void SetCategories(vtkChartXY& chart, const std::vector<std::string>& categories) {
  vtkAxis* x = chart.GetAxis(vtkAxis::BOTTOM);
  vtkNew<vtkDoubleArray> ticks;
  vtkNew<vtkStringArray> labels;
  for (std::size_t i = 0; i < categories.size(); ++i) {
    ticks->InsertNextValue(static_cast<double>(i + 1));
    labels->InsertNextValue(categories[i]);
  }
  x->SetCustomTickPositions(ticks, labels);
  x->SetBehavior(vtkAxis::FIXED);
  x->SetRange(0.4, static_cast<double>(categories.size()) + 0.6);
}

// The series' values as a table (x, y and, for a band, its upper edge); Error naming the chart
// and series when their lengths differ.
vtkSmartPointer<vtkTable> SeriesTable(const ChartSeries& s, const ChartOptions& o) {
  const bool band = s.style == ChartStyle::kBand;
  if (s.x.size() != s.y.size()) {
    throw Error("chart '" + o.title + "': series '" + s.name + "' has " +
                std::to_string(s.x.size()) + " x values and " + std::to_string(s.y.size()) +
                " y values");
  }
  if (band && s.y_upper.size() != s.y.size()) {
    throw Error("chart '" + o.title + "': band '" + s.name + "' has " + std::to_string(s.y.size()) +
                " lower and " + std::to_string(s.y_upper.size()) + " upper values");
  }
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> x, y, y2;
  x->SetName("x");
  y->SetName(s.name.c_str());
  y2->SetName((s.name + " upper").c_str());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    x->InsertNextValue(s.x[i]);
    y->InsertNextValue(s.y[i]);
    if (band) y2->InsertNextValue(s.y_upper[i]);
  }
  table->AddColumn(x);
  table->AddColumn(y);
  if (band) table->AddColumn(y2);
  return table;
}

// One series' plot on the chart: its kind, data, colour and width (bars side by side around
// each x: together 70 % of the spacing of the x values; vtkPlotBar draws a bar from
// x - width / 2 - offset).
void AddSeriesPlot(vtkChartXY& chart, const ChartSeries& s, vtkTable* table, const ChartOptions& o,
                   int bars, int& bar_index) {
  const bool band = s.style == ChartStyle::kBand;
  const int type = s.style == ChartStyle::kMarkers ? vtkChart::POINTS
                   : s.style == ChartStyle::kBars  ? vtkChart::BAR
                   : band                          ? vtkChart::AREA
                                                   : vtkChart::LINE;
  vtkPlot* plot = chart.AddPlot(type);
  if (band) {
    plot->SetInputData(table);
    plot->SetInputArray(0, "x");
    plot->SetInputArray(1, s.name);
    plot->SetInputArray(2, s.name + " upper");
  } else {
    plot->SetInputData(table, 0, 1);
  }
  plot->SetColor(s.rgb[0], s.rgb[1], s.rgb[2], band ? 70 : 255);
  if (auto* bar = vtkPlotBar::SafeDownCast(plot)) {
    double spacing = o.x_categories.empty() && s.x.size() > 1 ? 1e30 : 1.;
    for (std::size_t i = 1; i < s.x.size() && o.x_categories.empty(); ++i) {
      spacing = std::min(spacing, s.x[i] - s.x[i - 1]);
    }
    const double w = 0.7 * spacing / bars;
    bar->SetWidth(static_cast<float>(w));
    bar->SetOffset(static_cast<float>(0.35 * spacing - w * (bar_index + 0.5)));
    ++bar_index;
  } else if (!band) {  // a band's outline stays thin
    plot->SetWidth(s.style == ChartStyle::kMarkers ? 4.f : 2.5f);
  }
  plot->SetLabel(s.name);
}

// The window as SVG at `svg` (atomically); Error when VTK wrote nothing.
void ExportSvg(vtkRenderWindow* window, const std::string& title,
               const std::filesystem::path& svg) {
  WriteAtomically(svg, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkSVGExporter> exporter;
    exporter->SetRenderWindow(window);
    exporter->SetFileName(tmp.c_str());
    exporter->SetTitle(title.c_str());
    exporter->SetDrawBackground(true);
    exporter->Write();
    std::error_code ec;
    if (std::filesystem::file_size(tmp, ec) == 0 || ec) {
      throw Error("chart '" + title + "': VTK wrote no SVG to " + tmp.string());
    }
  });
}

}  // namespace

cv::Mat RenderChart(const std::vector<ChartSeries>& series, const ChartOptions& o,
                    const std::filesystem::path& svg) {
  o.Check();
  RequireDisplay();
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1., 1., 1.);
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetSize(o.width, o.height);
  view->GetRenderWindow()->SetMultiSamples(0);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(o.title);
  chart->GetTitleProperties()->SetFontSize(16);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(o.x_title);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(o.y_title);
  chart->SetShowLegend(true);
  std::size_t points = 0;
  int bars = 0;
  for (const ChartSeries& s : series) bars += s.style == ChartStyle::kBars && !s.x.empty();
  int bar_index = 0;
  if (!o.x_categories.empty()) SetCategories(*chart, o.x_categories);
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const ChartSeries& s : series) {
    auto table = SeriesTable(s, o);
    if (s.x.empty()) continue;
    tables.push_back(table);
    AddSeriesPlot(*chart, s, table, o, bars, bar_index);
    points += s.x.size();
  }
  if (points == 0) throw Error("chart '" + o.title + "': no data");
  cv::Mat image = internal::CaptureWindow(view->GetRenderWindow());
  if (!svg.empty()) ExportSvg(view->GetRenderWindow(), o.title, svg);
  return image;
}

ChartSeries SeriesOf(const std::string& name, const std::vector<double>& x,
                     const std::vector<double>& y, const unsigned char rgb[3], ChartStyle style) {
  ChartSeries s;
  s.name = name;
  s.style = style;
  std::copy(rgb, rgb + 3, s.rgb);
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
    }
  }
  return s;
}

}  // namespace tubescope
