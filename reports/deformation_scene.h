// Internal (it includes VTK; only .cc files include it): the VTK scene of a deformation
// rendering, shared by the offscreen renderings (deformation_render.cc), the interactive
// viewer (viewer.cc) and the console's 3D view (app/console). The mesh can be replaced (the
// viewer steps through frames) without rebuilding the window.
#pragma once

#include <vtkActor.h>
#include <vtkColorTransferFunction.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include <vector>

#include "reports/deformation_render.h"
#include "reports/mesh_values.h"

namespace tubescope::internal {

struct DeformationScene {
  vtkNew<vtkRenderer> renderer;
  // Replaceable before BuildScene (the console puts a Qt widget's render window here).
  vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
  vtkNew<vtkTextActor> text;
  vtkNew<vtkActor> actor;  // the mesh
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkColorTransferFunction> lut;
  vtkNew<vtkScalarBarActor> bar;
  std::vector<vtkSmartPointer<vtkActor>> rings;
  std::vector<double> sections_mm;
  double hm = 0., span = 1., radius = 100., range = 1.;
};

// Window (offscreen or not), colour map, scalar bar, caption; then SetSceneMesh.
void BuildScene(DeformationScene& scene, const TriangleMesh& mesh,
                const DeformationRenderOptions& options, bool offscreen = true);
// Replaces the mesh (and the section rings' radius). range_mm <= 0: the 99th percentile of
// |deviation|. Throws Error for an empty mesh or one without deviation.
void SetSceneMesh(DeformationScene& scene, const TriangleMesh& mesh, double range_mm);
// Colours the mesh last set by `values` (one per vertex; NaN grey), the scalar bar titled with
// their unit. Throws Error when the count is not the mesh's.
void SetSceneValues(DeformationScene& scene, const MeshValues& values);
// Places the camera for `view` (orthographic except the oblique one).
void PlaceCamera(DeformationScene& scene, View view);

}  // namespace tubescope::internal
