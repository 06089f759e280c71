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

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "reports/display.h"
#include "reports/vtk_capture.h"

namespace tubescope {

void ChartOptions::Check() const {
  options::ExpectInRange("width", width, 64, 16384);
  options::ExpectInRange("height", height, 64, 16384);
}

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
  if (!o.x_categories.empty()) {
    vtkAxis* x = chart->GetAxis(vtkAxis::BOTTOM);
    vtkNew<vtkDoubleArray> ticks;
    vtkNew<vtkStringArray> labels;
    for (std::size_t i = 0; i < o.x_categories.size(); ++i) {
      ticks->InsertNextValue(static_cast<double>(i + 1));
      labels->InsertNextValue(o.x_categories[i]);
    }
    x->SetCustomTickPositions(ticks, labels);
    x->SetBehavior(vtkAxis::FIXED);
    x->SetRange(0.4, static_cast<double>(o.x_categories.size()) + 0.6);
  }
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const ChartSeries& s : series) {
    if (s.x.size() != s.y.size()) {
      throw Error("chart '" + o.title + "': series '" + s.name + "' has " +
                  std::to_string(s.x.size()) + " x values and " + std::to_string(s.y.size()) +
                  " y values");
    }
    const bool band = s.style == ChartStyle::kBand;
    if (band && s.y_upper.size() != s.y.size()) {
      throw Error("chart '" + o.title + "': band '" + s.name + "' has " +
                  std::to_string(s.y.size()) + " lower and " + std::to_string(s.y_upper.size()) +
                  " upper values");
    }
    if (s.x.empty()) continue;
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
    tables.push_back(table);
    const int type = s.style == ChartStyle::kMarkers ? vtkChart::POINTS
                     : s.style == ChartStyle::kBars  ? vtkChart::BAR
                     : band                          ? vtkChart::AREA
                                                     : vtkChart::LINE;
    vtkPlot* plot = chart->AddPlot(type);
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
      // Bars side by side around each x: together 70 % of the spacing of the x values.
      // vtkPlotBar draws a bar from x - width / 2 - offset.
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
    points += s.x.size();
  }
  if (points == 0) throw Error("chart '" + o.title + "': no data");
  cv::Mat image = internal::CaptureWindow(view->GetRenderWindow());
  if (!svg.empty()) {
    WriteAtomically(svg, [&](const std::filesystem::path& tmp) {
      vtkNew<vtkSVGExporter> exporter;
      exporter->SetRenderWindow(view->GetRenderWindow());
      exporter->SetFileName(tmp.c_str());
      exporter->SetTitle(o.title.c_str());
      exporter->SetDrawBackground(true);
      exporter->Write();
      std::error_code ec;
      if (std::filesystem::file_size(tmp, ec) == 0 || ec) {
        throw Error("chart '" + o.title + "': VTK wrote no SVG to " + tmp.string());
      }
    });
  }
  return image;
}

}  // namespace tubescope
