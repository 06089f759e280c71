#include "app/console/scene_view.h"

#include <QMouseEvent>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>

#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkProperty.h>
#include <vtkSphereSource.h>
#include <vtkPolyDataMapper.h>
#include <vtkTextProperty.h>

#include <cmath>

#include <fmt/core.h>

#include "reports/deformation_scene.h"

namespace tubescope::console {

struct SceneView::Impl {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  internal::DeformationScene scene;
  vtkNew<vtkCellPicker> picker;
  vtkNew<vtkActor> marker;
  std::shared_ptr<const TriangleMesh> mesh;
  MeshValues values;
  bool built = false;
  QPoint press;
};

SceneView::SceneView(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  impl_->widget = new QVTKOpenGLNativeWidget(this);
  impl_->widget->setObjectName("view3d");
  impl_->widget->setRenderWindow(impl_->window);
  impl_->scene.window = impl_->window.Get();
  impl_->widget->installEventFilter(this);
  impl_->widget->setMinimumSize(320, 320);
  layout->addWidget(impl_->widget);
  // Before the first mesh: an empty white scene with a caption.
  impl_->scene.renderer->SetBackground(1., 1., 1.);
  impl_->scene.text->SetInput("no measured frame yet");
  impl_->scene.text->GetTextProperty()->SetColor(0., 0., 0.);
  impl_->scene.text->SetPosition(8, 8);
  impl_->scene.renderer->AddViewProp(impl_->scene.text);
  impl_->window->AddRenderer(impl_->scene.renderer);
  impl_->picker->SetTolerance(0.0005);
  impl_->picker->PickFromListOn();
  impl_->picker->AddPickList(impl_->scene.actor);
  vtkNew<vtkSphereSource> dot;
  dot->SetRadius(4.);
  vtkNew<vtkPolyDataMapper> dm;
  dm->SetInputConnection(dot->GetOutputPort());
  impl_->marker->SetMapper(dm);
  impl_->marker->GetProperty()->SetColor(0., 0., 0.);
  impl_->marker->PickableOff();
  impl_->marker->VisibilityOff();
  impl_->scene.renderer->AddActor(impl_->marker);
}

SceneView::~SceneView() = default;

void SceneView::SetMesh(std::shared_ptr<const TriangleMesh> mesh, const MeshValues& values,
                        const std::vector<double>& sections_mm, double range_mm,
                        const std::string& caption) {
  if (!mesh || mesh->vertices.empty()) return;
  Impl& v = *impl_;
  const bool first = !v.built;
  if (first) {
    DeformationRenderOptions o;
    o.sections_mm = sections_mm;
    o.range_mm = range_mm;
    o.width = std::max(64, width());
    o.height = std::max(64, height());
    internal::BuildScene(v.scene, *mesh, o, /*offscreen=*/false);
    v.built = true;
  } else {
    internal::SetSceneMesh(v.scene, *mesh, range_mm);
  }
  if (values.quantity != MeshQuantity::kDeviation) internal::SetSceneValues(v.scene, values);
  v.values = values;
  v.mesh = std::move(mesh);
  v.scene.text->SetInput(caption.c_str());
  if (first) internal::PlaceCamera(v.scene, View::kOblique);
  v.marker->VisibilityOff();
  v.widget->renderWindow()->Render();
  v.widget->update();
}

PickInfo SceneView::Pick(int x, int y) {
  Impl& v = *impl_;
  PickInfo pick;
  const double r = v.widget->devicePixelRatioF();
  const int px = static_cast<int>(x * r), py = static_cast<int>((v.widget->height() - y) * r);
  if (v.built && v.mesh &&
      v.picker->Pick(px, py, 0., v.scene.renderer) && v.picker->GetActor() == v.scene.actor.Get()) {
    double p[3];
    v.picker->GetPickPosition(p);
    pick.hit = true;
    pick.height_mm = p[1];
    const double a = std::atan2(p[2], p[0]) * 180. / M_PI;
    pick.angle_deg = a < 0. ? a + 360. : a;
    const vtkIdType id = v.picker->GetPointId();
    if (id >= 0 && static_cast<std::size_t>(id) < v.mesh->deviation_mm.size()) {
      pick.deviation_mm = v.mesh->deviation_mm[static_cast<std::size_t>(id)];
      if (static_cast<std::size_t>(id) < v.values.values.size()) {
        pick.value = v.values.values[static_cast<std::size_t>(id)];
      }
    }
    v.marker->SetPosition(p);
    v.marker->VisibilityOn();
  } else {
    v.marker->VisibilityOff();
  }
  v.widget->renderWindow()->Render();
  v.widget->update();
  emit Picked(pick);
  return pick;
}

const MeshValues& SceneView::values() const { return impl_->values; }

QImage SceneView::Grab() { return impl_->widget->grabFramebuffer(); }

bool SceneView::eventFilter(QObject* watched, QEvent* event) {
  if (watched == impl_->widget) {
    if (event->type() == QEvent::MouseButtonPress) {
      impl_->press = static_cast<QMouseEvent*>(event)->pos();
    } else if (event->type() == QEvent::MouseButtonRelease) {
      auto* me = static_cast<QMouseEvent*>(event);
      // A click, not the end of a rotation: pick.
      if (me->button() == Qt::LeftButton && (me->pos() - impl_->press).manhattanLength() < 4) {
        Pick(me->pos().x(), me->pos().y());
      }
    }
  }
  return QWidget::eventFilter(watched, event);
}

}  // namespace tubescope::console
