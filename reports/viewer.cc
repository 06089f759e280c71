#include "reports/viewer.h"

#include <vtkCallbackCommand.h>
#include <vtkCellPicker.h>
#include <vtkCommand.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkSliderRepresentation2D.h>
#include <vtkSliderWidget.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <optional>
#include <cmath>

#include <fmt/core.h>

#include "core/util/error.h"
#include "reports/deformation_scene.h"
#include "reports/display.h"
#include "reports/vtk_capture.h"

namespace tubescope {

// VTK's trackball style with its own key bindings replaced by the viewer's and a click
// (press and release within 3 px) turned into a pick.
class ViewerStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static ViewerStyle* New();
  vtkTypeMacro(ViewerStyle, vtkInteractorStyleTrackballCamera) Viewer::Impl* viewer = nullptr;
  void OnChar() override {}  // no VTK defaults (w/s/3/e/...): keys are handled in OnKeyPress
  void OnKeyPress() override;
  void OnLeftButtonDown() override {
    const int* p = GetInteractor()->GetEventPosition();
    down_[0] = p[0];
    down_[1] = p[1];
    vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override;

 private:
  int down_[2] = {0, 0};
};
vtkStandardNewMacro(ViewerStyle);

struct Viewer::Impl {
  FrameMeshes meshes;
  ViewerOptions options;
  std::map<int, std::filesystem::path> field_files;
  std::map<MeshQuantity, double> ranges;  // one colour range per quantity for every frame
  MeshValues values;
  internal::DeformationScene scene;
  vtkNew<vtkRenderWindowInteractor> interactor;
  vtkNew<ViewerStyle> style;
  vtkNew<vtkCellPicker> picker;
  vtkNew<vtkTextActor> info, help;
  vtkNew<vtkActor> marker;
  vtkNew<vtkSliderRepresentation2D> slider_rep;
  vtkNew<vtkSliderWidget> slider;
  TriangleMesh mesh;
  std::size_t index = 0;
  ViewerPick pick;
  View view = View::kOblique;
  bool quit = false, running = false;

  Impl(const FrameMeshes& m, const ViewerOptions& o, std::map<int, std::filesystem::path> f)
      : meshes(m), options(o), field_files(std::move(f)) {}

  std::string Caption() const {
    const FrameMeshRef& f = meshes.frames()[index];
    std::string c = fmt::format("frame {}  t = {:g} s   ({} of {})   colour: {}", f.frame,
                                f.timestamp_s, index + 1, meshes.frames().size(),
                                Describe(options.quantity));
    if (options.quantity != MeshQuantity::kDeviation && values.measured == 0) {
      c += field_files.count(f.frame) ? " (none measured on this mesh)" : " (no field for this frame)";
    }
    return c;
  }

  std::optional<FrameField> FieldOf(int frame) const {
    const auto it = field_files.find(frame);
    if (it == field_files.end()) return std::nullopt;
    return ReadFieldFile(it->second);
  }

  // The field colour range of the quantity: from the last frame with a field, fixed after.
  double FieldRange(MeshQuantity q) {
    if (const auto it = ranges.find(q); it != ranges.end()) return it->second;
    double range = 0.;
    for (auto it = meshes.frames().rbegin(); it != meshes.frames().rend() && range <= 0.; ++it) {
      if (const auto f = FieldOf(it->frame)) {
        const std::size_t k = static_cast<std::size_t>(meshes.frames().rend() - it - 1);
        range = ValuesOnMesh(meshes.Load(k), q, &*f).range;
      }
    }
    return ranges[q] = range;
  }

  void Colour() {
    values = MeshValues{};
    values.values = mesh.deviation_mm;
    if (options.quantity == MeshQuantity::kDeviation) return;
    const auto f = FieldOf(meshes.frames()[index].frame);
    values = ValuesOnMesh(mesh, options.quantity, f ? &*f : nullptr, FieldRange(options.quantity));
    internal::SetSceneValues(scene, values);
  }

  void Show(std::size_t i) {
    index = std::min(i, meshes.frames().size() - 1);
    mesh = meshes.Load(index);
    internal::SetSceneMesh(scene, mesh, options.range_mm);
    Colour();
    scene.text->SetInput(Caption().c_str());
    slider_rep->SetValue(static_cast<double>(index));
    marker->VisibilityOff();
    info->SetInput("click the surface: height, angle, radial deviation");
    scene.window->Render();
  }

  bool HandleKey(const std::string& key) {
    const std::size_t n = meshes.frames().size();
    if (key == "Right" || key == "n") {
      if (index + 1 < n) Show(index + 1);
    } else if (key == "Left" || key == "p") {
      if (index > 0) Show(index - 1);
    } else if (key == "Home") {
      Show(0);
    } else if (key == "End") {
      Show(n - 1);
    } else if (key == "f" || key == "b" || key == "l" || key == "r" || key == "o") {
      view = key == "f"   ? View::kFront
             : key == "b" ? View::kBack
             : key == "l" ? View::kLeft
             : key == "r" ? View::kRight
                          : View::kOblique;
      internal::PlaceCamera(scene, view);
      scene.window->Render();
    } else if (key == "d" || key == "h" || key == "a" || key == "u") {
      options.quantity = key == "d"   ? MeshQuantity::kDeviation
                         : key == "h" ? MeshQuantity::kHoopStrain
                         : key == "a" ? MeshQuantity::kAxialStrain
                                      : MeshQuantity::kDisplacement;
      Show(index);
    } else if (key == "q" || key == "Escape") {
      quit = true;
      if (running) interactor->TerminateApp();
      return false;
    }
    return true;
  }

  // (x, y): VTK display coordinates (origin bottom-left).
  void Pick(int x, int y) {
    pick = {};
    if (picker->Pick(x, y, 0., scene.renderer) && picker->GetActor() == scene.actor.Get()) {
      double p[3];
      picker->GetPickPosition(p);
      pick.hit = true;
      pick.height_mm = p[1];
      double a = std::atan2(p[2], p[0]) * 180. / M_PI;
      pick.angle_deg = a < 0. ? a + 360. : a;
      const vtkIdType id = picker->GetPointId();
      if (id >= 0 && static_cast<std::size_t>(id) < mesh.deviation_mm.size()) {
        pick.deviation_mm = mesh.deviation_mm[static_cast<std::size_t>(id)];
        pick.value = values.values[static_cast<std::size_t>(id)];
      }
      marker->SetPosition(p);
      marker->VisibilityOn();
      std::string text = fmt::format("height {:.1f} mm   angle {:.1f} deg   deviation {:+.2f} mm",
                                     pick.height_mm, pick.angle_deg, pick.deviation_mm);
      if (options.quantity != MeshQuantity::kDeviation) {
        text += std::isfinite(pick.value)
                    ? fmt::format("   {} {:+.{}f} {}", Describe(options.quantity), pick.value,
                                  values.unit == "mm" ? 3 : 0, values.unit)
                    : fmt::format("   {}: not measured here", Describe(options.quantity));
      }
      info->SetInput(text.c_str());
    } else {
      marker->VisibilityOff();
      info->SetInput("no surface under the cursor");
    }
    scene.window->Render();
  }
};

void ViewerStyle::OnKeyPress() {
  if (viewer) viewer->HandleKey(GetInteractor()->GetKeySym() ? GetInteractor()->GetKeySym() : "");
}

void ViewerStyle::OnLeftButtonUp() {
  vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
  const int* p = GetInteractor()->GetEventPosition();
  if (viewer && std::abs(p[0] - down_[0]) <= 3 && std::abs(p[1] - down_[1]) <= 3) {
    viewer->Pick(p[0], p[1]);
  }
}

void ViewerOptions::Check() const {
  options::ExpectInRange("width", width, 64, 16384);
  options::ExpectInRange("height", height, 64, 16384);
  options::ExpectNonNegative("range_mm", range_mm);
}

namespace {

// The frame caption's companions: the pick info and the key help, black, in the top left.
void AddOverlays(Viewer::Impl& v) {
  for (vtkTextActor* t : {v.info.Get(), v.help.Get()}) {
    t->GetTextProperty()->SetColor(0., 0., 0.);
    t->GetTextProperty()->SetFontSize(14);
    v.scene.renderer->AddViewProp(t);
  }
  v.info->SetInput("click the surface: height, angle, radial deviation");
  v.info->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  v.info->SetPosition(0.01, 0.95);
  v.help->SetInput(
      "Left/Right or p/n: frame   Home/End   f b l r o: views   d h a u: deviation, hoop, "
      "axial, displacement   drag: rotate   q: quit");
  v.help->GetTextProperty()->SetFontSize(12);
  v.help->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  v.help->SetPosition(0.01, 0.91);
}

// The picked point's marker (hidden until a pick) and the picker on the mesh alone.
void AddPicking(Viewer::Impl& v) {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(4.);
  vtkNew<vtkPolyDataMapper> sm;
  sm->SetInputConnection(sphere->GetOutputPort());
  v.marker->SetMapper(sm);
  v.marker->GetProperty()->SetColor(0.1, 0.9, 0.1);
  v.marker->PickableOff();
  v.marker->VisibilityOff();
  v.scene.renderer->AddActor(v.marker);
  v.picker->SetTolerance(0.0005);
  v.picker->PickFromListOn();
  v.picker->AddPickList(v.scene.actor);
}

// The frame slider at the bottom (enabled with more than one frame): sliding shows the frame.
void AddSlider(Viewer::Impl& v, std::size_t n) {
  v.slider_rep->SetMinimumValue(0.);
  v.slider_rep->SetMaximumValue(std::max<double>(1., static_cast<double>(n - 1)));
  v.slider_rep->SetValue(static_cast<double>(v.index));
  v.slider_rep->SetTitleText("frame");
  v.slider_rep->SetLabelFormat("%.0f");
  v.slider_rep->GetPoint1Coordinate()->SetCoordinateSystemToNormalizedDisplay();
  v.slider_rep->GetPoint1Coordinate()->SetValue(0.25, 0.06);
  v.slider_rep->GetPoint2Coordinate()->SetCoordinateSystemToNormalizedDisplay();
  v.slider_rep->GetPoint2Coordinate()->SetValue(0.75, 0.06);
  v.slider_rep->GetTitleProperty()->SetColor(0., 0., 0.);
  v.slider_rep->GetLabelProperty()->SetColor(0., 0., 0.);
  v.slider_rep->GetTubeProperty()->SetColor(0.5, 0.5, 0.5);
  v.slider_rep->GetCapProperty()->SetColor(0.3, 0.3, 0.3);
  v.slider_rep->GetSliderProperty()->SetColor(0.1, 0.3, 0.8);
  v.slider->SetInteractor(v.interactor);
  v.slider->SetRepresentation(v.slider_rep);
  v.slider->SetAnimationModeToAnimate();
  vtkNew<vtkCallbackCommand> on_slide;
  on_slide->SetClientData(&v);
  on_slide->SetCallback([](vtkObject*, unsigned long, void* data, void*) {
    auto* self = static_cast<Viewer::Impl*>(data);
    const auto i = static_cast<std::size_t>(std::lround(self->slider_rep->GetValue()));
    if (i != self->index) self->Show(i);
  });
  v.slider->AddObserver(vtkCommand::InteractionEvent, on_slide);
  if (n > 1) v.slider->EnabledOn();
}

// One colour range for every frame, from the last (most deformed) frame: its 99th percentile
// |deviation|, at least 1 mm.
double ColourRange(const FrameMeshes& meshes) {
  const TriangleMesh last = meshes.Load(meshes.frames().size() - 1);
  std::vector<float> a;
  for (float d : last.deviation_mm) a.push_back(std::abs(d));
  std::nth_element(a.begin(), a.begin() + a.size() * 99 / 100, a.end());
  return std::max(1., static_cast<double>(a[a.size() * 99 / 100]));
}

}  // namespace

Viewer::Viewer(const FrameMeshes& meshes, std::size_t start, const ViewerOptions& o,
               std::map<int, std::filesystem::path> field_files)
    : impl_(std::make_unique<Impl>(meshes, o, std::move(field_files))) {
  o.Check();
  RequireDisplay();
  if (meshes.empty()) throw Error("view: no processed frame with a mesh (run tubescope process)");
  Impl& v = *impl_;
  const std::size_t n = meshes.frames().size();
  if (v.options.range_mm <= 0.) v.options.range_mm = ColourRange(meshes);
  DeformationRenderOptions ro;
  ro.width = o.width;
  ro.height = o.height;
  ro.range_mm = v.options.range_mm;
  ro.sections_mm = o.sections_mm;
  v.index = std::min(start, n - 1);
  v.mesh = meshes.Load(v.index);
  internal::BuildScene(v.scene, v.mesh, ro, /*offscreen=*/false);
  v.Colour();
  v.scene.window->SetWindowName("TubeScope view");
  v.scene.text->SetInput(v.Caption().c_str());
  AddOverlays(v);
  AddPicking(v);
  v.interactor->SetRenderWindow(v.scene.window);
  v.interactor->SetPicker(v.picker);
  v.style->viewer = &v;
  v.interactor->SetInteractorStyle(v.style);
  v.interactor->Initialize();
  AddSlider(v, n);
  internal::PlaceCamera(v.scene, v.view);
  v.scene.window->Render();
}

Viewer::~Viewer() {
  if (impl_) {
    impl_->slider->EnabledOff();
    impl_->scene.window->Finalize();
  }
}

std::size_t Viewer::current() const { return impl_->index; }

MeshQuantity Viewer::quantity() const { return impl_->options.quantity; }

bool Viewer::PressKey(const std::string& keysym) {
  vtkRenderWindowInteractor* i = impl_->interactor;
  const char code = keysym.size() == 1 ? keysym[0] : 0;
  i->SetKeyEventInformation(0, 0, code, 1, keysym.c_str());
  i->InvokeEvent(vtkCommand::KeyPressEvent, nullptr);
  i->InvokeEvent(vtkCommand::KeyReleaseEvent, nullptr);
  return !impl_->quit;
}

ViewerPick Viewer::ClickAt(int x, int y) {
  vtkRenderWindowInteractor* i = impl_->interactor;
  const int* size = impl_->scene.window->GetSize();
  const int vy = size[1] - 1 - y;
  impl_->pick = {};
  i->SetEventInformation(x, vy, 0, 0);
  i->InvokeEvent(vtkCommand::LeftButtonPressEvent, nullptr);
  i->SetEventInformation(x, vy, 0, 0);
  i->InvokeEvent(vtkCommand::LeftButtonReleaseEvent, nullptr);
  return impl_->pick;
}

const ViewerPick& Viewer::last_pick() const { return impl_->pick; }

cv::Mat Viewer::Capture() { return internal::CaptureWindow(impl_->scene.window); }

void Viewer::Run() {
  if (impl_->quit) return;
  impl_->running = true;
  impl_->interactor->Start();
  impl_->running = false;
}

}  // namespace tubescope
