// The console's 3D view: the latest mesh coloured by radial deviation (or a field quantity) with the report's
// colour map, scalar bar and section rings (reports/deformation_scene.h) in a VTK Qt widget;
// rotate / zoom / pan with the mouse, a click without dragging picks the surface point and
// reports its height, angle and deviation. VTK stays inside scene_view.cc.
#pragma once

#include <QImage>
#include <QWidget>

#include <memory>
#include <string>
#include <vector>

#include "analysis/surface/surface_mesh.h"
#include "reports/mesh_values.h"

namespace tubescope::console {

struct PickInfo {
  bool hit = false;
  double height_mm = 0., angle_deg = 0., deviation_mm = 0.;  // the first frame's specimen frame
  double value = 0.;  // the coloured quantity there (NaN: not measured)
};

class SceneView : public QWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;
  // The mesh coloured by `values` (ValuesOnMesh of it; the deviation at `range_mm` when they
  // are the deviation's).
  void SetMesh(std::shared_ptr<const TriangleMesh> mesh, const MeshValues& values,
               const std::vector<double>& sections_mm, double range_mm, const std::string& caption);
  PickInfo Pick(int x, int y);  // widget pixels, from the top-left
  QImage Grab();                // the rendered framebuffer
  const MeshValues& values() const;  // what the mesh is coloured by

 signals:
  void Picked(const PickInfo& pick);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubescope::console
