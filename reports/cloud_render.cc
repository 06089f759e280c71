#include "reports/cloud_render.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include "core/util/error.h"
#include "reports/display.h"
#include "reports/vtk_capture.h"

namespace tubescope {

cv::Mat RenderClouds(const std::vector<CloudLayer>& layers, int width, int height) {
  RequireDisplay();
  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1., 1., 1.);
  std::size_t total = 0;
  int row = 0;
  for (const CloudLayer& l : layers) {
    if (l.points.empty()) continue;
    total += l.points.size();
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> verts;
    for (const Eigen::Vector3f& p : l.points) {
      const vtkIdType id = pts->InsertNextPoint(p.x(), p.y(), p.z());
      verts->InsertNextCell(1, &id);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(pts);
    poly->SetVerts(verts);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(l.rgb[0] / 255., l.rgb[1] / 255., l.rgb[2] / 255.);
    actor->GetProperty()->SetPointSize(2.f);
    renderer->AddActor(actor);
    vtkNew<vtkTextActor> label;
    label->SetInput(l.name.c_str());
    label->SetPosition(10, height - 28 - 22 * row++);
    label->GetTextProperty()->SetFontSize(16);
    label->GetTextProperty()->SetColor(l.rgb[0] / 255., l.rgb[1] / 255., l.rgb[2] / 255.);
    renderer->AddViewProp(label);
  }
  if (total == 0) throw Error("render: no points in any cloud");
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(width, height);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
  vtkCamera* cam = renderer->GetActiveCamera();
  cam->SetPosition(1., 0.8, 1.2);
  cam->SetFocalPoint(0., 0., 0.);
  cam->SetViewUp(0., 1., 0.);
  renderer->ResetCamera();
  return internal::CaptureWindow(window);
}

}  // namespace tubescope
