// The console's 3D view: the latest mesh coloured by radial deviation with the report's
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

namespace tubescope::console {

struct PickInfo {
  bool hit = false;
  double height_mm = 0., angle_deg = 0., deviation_mm = 0.;  // the first frame's specimen frame
};

class SceneView : public QWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;
  void SetMesh(std::shared_ptr<const TriangleMesh> mesh, const std::vector<double>& sections_mm,
               double range_mm, const std::string& caption);
  PickInfo Pick(int x, int y);  // widget pixels, from the top-left
  QImage Grab();                // the rendered framebuffer

 signals:
  void Picked(double height_mm, double angle_deg, double deviation_mm, bool hit);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubescope::console
