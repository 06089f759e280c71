#include "reports/deformation_render.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkColorTransferFunction.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "core/util/error.h"
#include "reports/deformation_scene.h"
#include "reports/display.h"
#include "reports/vtk_capture.h"

namespace tubescope {

std::string ToString(View v) {
  switch (v) {
    case View::kFront:
      return "front";
    case View::kLeft:
      return "left";
    case View::kRight:
      return "right";
    case View::kBack:
      return "back";
    case View::kOblique:
      return "oblique";
  }
  return "?";
}

namespace internal {
namespace {

// The diverging map over [-range, range] (NaN grey) and the scalar bar's title and labels.
void SetColourRange(DeformationScene& scene, double range, const std::string& unit,
                    const std::string& format) {
  scene.range = range;
  scene.lut->RemoveAllPoints();
  scene.lut->AddRGBPoint(-range, 0.230, 0.299, 0.754);
  scene.lut->AddRGBPoint(0., 0.865, 0.865, 0.865);
  scene.lut->AddRGBPoint(range, 0.706, 0.016, 0.150);
  scene.lut->SetNanColor(0.55, 0.55, 0.55);
  if (scene.actor->GetMapper()) scene.actor->GetMapper()->SetScalarRange(-range, range);
  scene.bar->SetTitle(unit.c_str());
  scene.bar->SetLabelFormat(format.c_str());
}

}  // namespace

void SetSceneMesh(DeformationScene& scene, const TriangleMesh& mesh, double range_mm) {
  if (mesh.vertices.empty() || mesh.faces.empty()) throw Error("render: the mesh is empty");
  if (mesh.deviation_mm.size() != mesh.vertices.size()) {
    throw Error("render: the mesh has no per-vertex deviation");
  }
  double range = range_mm;
  if (range <= 0.) {
    std::vector<float> a;
    for (float d : mesh.deviation_mm) a.push_back(std::abs(d));
    std::nth_element(a.begin(), a.begin() + a.size() * 99 / 100, a.end());
    range = std::max(0.1, static_cast<double>(a[a.size() * 99 / 100]));
  }
  double y0 = 1e30, y1 = -1e30;
  std::vector<double> radii;
  vtkNew<vtkPoints> points;
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("deviation");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    points->InsertNextPoint(v.x(), v.y(), v.z());
    scalars->InsertNextValue(mesh.deviation_mm[i]);
    y0 = std::min<double>(y0, v.y());
    y1 = std::max<double>(y1, v.y());
    if (i % 16 == 0) radii.push_back(std::hypot(v.x(), v.z()));
  }
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  scene.radius = radii[radii.size() / 2];
  vtkNew<vtkCellArray> cells;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const vtkIdType ids[3] = {f[0], f[1], f[2]};
    cells->InsertNextCell(3, ids);
  }
  scene.poly->SetPoints(points);
  scene.poly->SetPolys(cells);
  scene.poly->GetPointData()->SetScalars(scalars);
  scene.poly->Modified();

  SetColourRange(scene, range, "mm", "%+.1f");

  for (const auto& ring : scene.rings) scene.renderer->RemoveActor(ring);
  scene.rings.clear();
  for (double h : scene.sections_mm) {
    vtkNew<vtkRegularPolygonSource> ring;
    ring->SetNumberOfSides(120);
    ring->SetRadius(scene.radius + 3.);
    ring->SetCenter(0., h, 0.);
    ring->SetNormal(0., 1., 0.);
    ring->GeneratePolygonOff();
    vtkNew<vtkPolyDataMapper> rm;
    rm->SetInputConnection(ring->GetOutputPort());
    auto ra = vtkSmartPointer<vtkActor>::New();
    ra->SetMapper(rm);
    ra->GetProperty()->SetColor(0., 0., 0.);
    ra->GetProperty()->SetLineWidth(2.);
    ra->PickableOff();
    scene.renderer->AddActor(ra);
    scene.rings.push_back(ra);
  }
  scene.hm = 0.5 * (y0 + y1);
  scene.span = y1 - y0;
}

void SetSceneValues(DeformationScene& scene, const MeshValues& v) {
  if (static_cast<vtkIdType>(v.values.size()) != scene.poly->GetNumberOfPoints()) {
    throw Error(fmt::format("render: {} values for a mesh of {} vertices", v.values.size(),
                            scene.poly->GetNumberOfPoints()));
  }
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName(ToString(v.quantity).c_str());
  for (float x : v.values) scalars->InsertNextValue(x);
  scene.poly->GetPointData()->SetScalars(scalars);
  scene.poly->Modified();
  SetColourRange(scene, v.range, v.unit, v.format);
}

void BuildScene(DeformationScene& scene, const TriangleMesh& mesh,
                const DeformationRenderOptions& o, bool offscreen) {
  RequireDisplay();
  scene.sections_mm = o.sections_mm;
  scene.lut->SetColorSpaceToDiverging();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(scene.poly);
  mapper->SetLookupTable(scene.lut);
  mapper->SetScalarModeToUsePointData();
  scene.actor->SetMapper(mapper);
  scene.actor->GetProperty()->SetAmbient(0.35);
  scene.actor->GetProperty()->SetDiffuse(0.65);
  SetSceneMesh(scene, mesh, o.range_mm);

  vtkRenderer* renderer = scene.renderer;
  renderer->SetBackground(1., 1., 1.);
  renderer->AddActor(scene.actor);
  vtkScalarBarActor* bar = scene.bar;
  bar->SetLookupTable(scene.lut);
  bar->SetNumberOfLabels(5);
  bar->SetPosition(0.86, 0.1);
  bar->SetWidth(0.12);
  bar->SetHeight(0.8);
  bar->GetTitleTextProperty()->SetColor(0., 0., 0.);
  bar->GetLabelTextProperty()->SetColor(0., 0., 0.);
  bar->GetTitleTextProperty()->SetFontSize(12);
  bar->GetLabelTextProperty()->SetFontSize(11);
  bar->UnconstrainedFontSizeOn();
  renderer->AddViewProp(bar);
  vtkTextActor* text = scene.text;
  text->SetPosition(8, 8);
  text->GetTextProperty()->SetColor(0., 0., 0.);
  text->GetTextProperty()->SetFontSize(14);
  renderer->AddViewProp(text);

  scene.window->SetOffScreenRendering(offscreen ? 1 : 0);
  scene.window->SetSize(o.width, o.height);
  scene.window->AddRenderer(renderer);
  scene.window->SetMultiSamples(0);
}

void PlaceCamera(DeformationScene& scene, View view) {
  const double hm = scene.hm, span = scene.span;
  vtkCamera* cam = scene.renderer->GetActiveCamera();
  cam->SetFocalPoint(0., hm, 0.);
  cam->SetViewUp(0., 1., 0.);
  const double d = 3. * span;
  switch (view) {
    case View::kFront:
      cam->SetPosition(0., hm, d);
      break;
    case View::kBack:
      cam->SetPosition(0., hm, -d);
      break;
    case View::kLeft:
      cam->SetPosition(-d, hm, 0.);
      break;
    case View::kRight:
      cam->SetPosition(d, hm, 0.);
      break;
    case View::kOblique:
      cam->SetPosition(0.6 * d, hm + 0.4 * d, 0.7 * d);
      break;
  }
  if (view != View::kOblique) {
    cam->ParallelProjectionOn();
    cam->SetParallelScale(0.55 * span);
  } else {
    cam->ParallelProjectionOff();
    cam->SetViewAngle(25.);
  }
  scene.renderer->ResetCameraClippingRange();
}

}  // namespace internal

void DeformationRenderOptions::Check() const {
  options::ExpectInRange("width", width, 64, 16384);
  options::ExpectInRange("height", height, 64, 16384);
  options::ExpectNonNegative("range_mm", range_mm);
}

namespace {

using internal::DeformationScene;

cv::Mat RenderView(DeformationScene& scene, View view, const DeformationRenderOptions& o) {
  scene.text->SetInput(
      fmt::format("{}{}{}", o.caption, o.caption.empty() ? "" : "   ", ToString(view)).c_str());
  internal::PlaceCamera(scene, view);
  return internal::CaptureWindow(scene.window);
}

}  // namespace

cv::Mat RenderDeformationView(const TriangleMesh& mesh, View view,
                              const DeformationRenderOptions& o) {
  DeformationScene scene;
  internal::BuildScene(scene, mesh, o);
  return RenderView(scene, view, o);
}

cv::Mat RenderDeformationSheet(const TriangleMesh& mesh, const DeformationRenderOptions& o) {
  o.Check();
  DeformationScene scene;
  internal::BuildScene(scene, mesh, o);
  std::vector<cv::Mat> tiles;
  for (View v : {View::kFront, View::kLeft, View::kRight, View::kBack, View::kOblique}) {
    tiles.push_back(RenderView(scene, v, o));
  }
  cv::Mat sheet;
  cv::hconcat(tiles, sheet);
  return sheet;
}

}  // namespace tubescope
