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
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>


#include "core/error.h"
#include "reports/display.h"
#include "reports/vtk_capture.h"

namespace tubescope {

cv::Mat RenderChart(const std::vector<ChartSeries>& series, const ChartOptions& o) {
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
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const ChartSeries& s : series) {
    if (s.x.size() != s.y.size()) {
      throw Error("chart '" + o.title + "': series '" + s.name + "' has " +
                  std::to_string(s.x.size()) + " x values and " + std::to_string(s.y.size()) +
                  " y values");
    }
    if (s.x.empty()) continue;
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x, y;
    x->SetName("x");
    y->SetName(s.name.c_str());
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x->InsertNextValue(s.x[i]);
      y->InsertNextValue(s.y[i]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    tables.push_back(table);
    vtkPlot* plot = chart->AddPlot(s.markers ? vtkChart::POINTS : vtkChart::LINE);
    plot->SetInputData(table, 0, 1);
    plot->SetColor(s.rgb[0], s.rgb[1], s.rgb[2], 255);
    plot->SetWidth(s.markers ? 4.f : 2.5f);
    plot->SetLabel(s.name);
    points += s.x.size();
  }
  if (points == 0) throw Error("chart '" + o.title + "': no data");
  return internal::CaptureWindow(view->GetRenderWindow());
}

}  // namespace tubescope
