// The operator console's window (Qt + VTK): go/no-go list and controls on top, the
// four camera tiles, the 3D view of the latest mesh (or its unwrapped radial map), diameter
// and drift charts, the event log with notes, and in record mode a time slider. The window
// only reads what the engine's threads publish: a display thread of its own turns the
// record's state into a Snapshot and hands it to the GUI thread, which only paints.
// Internal to app/console (Qt and VTK headers stay in the .cc files of this folder).
#pragma once

#include <QMainWindow>

#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/console/engine.h"
#include "app/console/go_no_go.h"
#include "app/console/scene_view.h"
#include "app/console/snapshot.h"
#include "core/record/rig.h"

class QLabel;
class QLayout;
class QPushButton;
class QDoubleSpinBox;
class QLineEdit;
class QSlider;
class QSplitter;
class QStackedWidget;
class QTableWidget;
class QTreeWidget;
class QComboBox;

namespace tubescope::console {

class ChartWidget;
class DisplayThread;

struct WindowOptions {
  int planned_shots = 1000;  // for the disk-space check
  bool check_cameras = true; // live: discover the cameras (Aravis) for the go/no-go list
};

class ConsoleWindow : public QMainWindow {
  Q_OBJECT

 public:
  // Starts the engine's threads (throws Error like Engine) and the display thread.
  ConsoleWindow(EngineOptions engine, WindowOptions options = {}, QWidget* parent = nullptr);
  ~ConsoleWindow() override;

  // For tests and scripts, what a person reads off the window.
  const Snapshot& snapshot() const { return snapshot_; }
  const std::vector<GoNoGoItem>& go_no_go() const { return go_no_go_; }
  bool go_no_go_done() const { return go_no_go_done_; }
  bool banner_shown() const;
  QString banner_text() const;
  // Milliseconds from a frame's measurements being stored to the window showing them (the
  // latest measured frame; -1 before any).
  double last_update_ms() const { return last_update_ms_; }
  const std::vector<double>& update_ms() const { return update_ms_; }  // every measured frame
  int applied_measured() const { return applied_measured_; }
  Engine& engine() { return *engine_; }
  // Picks the surface under the 3D view's pixel (x, y from the top-left).
  PickInfo PickAt(int x, int y);
  // The 3D view's framebuffer (the QWidget grab does not hold OpenGL content).
  QImage Grab3D();
  void Override(const QString& reason);  // Start despite red items; the reason is logged
  void ShowRadialMap(bool on);
  void SeekFrame(int frame);  // record mode: the slider
  // Colours the 3D view by `q` (the "colour" selector): the shown frame's field where it has
  // one, grey where not.
  void SetColour(MeshQuantity q);

 signals:
  void SnapshotApplied();

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  // The window's widgets, built once by the constructor (in this order: Qt's object tree and the
  // focus order follow it).
  void BuildLayout();
  QLayout* BuildTop(QWidget* central);  // go/no-go list and controls
  void BuildControls(QWidget* box);
  QWidget* BuildTiles(QWidget* parent, const Rig& rig);   // one camera tile each
  QWidget* BuildView(QWidget* parent);                    // 3D view, map, picking
  QWidget* BuildCharts(QWidget* parent, const Rig& rig);  // section, diameter and drift charts
  QWidget* BuildLog(QWidget* parent);                     // event log, notes, time slider
  QLayout* BuildNoteRow(QWidget* log_box);
  void RestoreLayout();
  void Apply(Snapshot s, double measured_at_ms);
  void ApplyTiles();
  void ApplyCharts();
  void ApplyEvents();
  void ApplyBanner();
  void ApplyControls();
  void OnEngineEvent(const EngineEvent& e);
  void RunGoNoGo();
  void ApplyGoNoGo(std::vector<GoNoGoItem> items);
  void OnPick(PickInfo pick);
  void ShowMesh();  // the snapshot's mesh in the 3D view, coloured by the selector's quantity
  void Refresh(std::optional<int> at_frame = std::nullopt);
  std::optional<int> ShownFrame() const;  // record mode: the slider's frame

  std::unique_ptr<Engine> engine_;
  WindowOptions options_;
  std::unique_ptr<DisplayThread> display_;
  Snapshot snapshot_;
  std::shared_ptr<const FrameField> shown_field_;  // the field the 3D view is coloured with
  std::vector<GoNoGoItem> go_no_go_;
  bool go_no_go_done_ = false, overridden_ = false;
  double last_update_ms_ = -1.;
  std::vector<double> update_ms_;
  int applied_measured_ = 0;
  std::mutex health_mutex_;
  LiveHealth health_;  // the recorder's camera states (live mode)
  std::string engine_message_;

  QLabel* banner_ = nullptr;
  QLabel* status_ = nullptr;
  QTreeWidget* checks_ = nullptr;
  QPushButton *start_ = nullptr, *pause_ = nullptr, *stop_ = nullptr, *mark_ = nullptr,
              *override_ = nullptr, *recheck_ = nullptr, *toggle_map_ = nullptr,
              *add_note_ = nullptr;
  QDoubleSpinBox* interval_ = nullptr;
  QLineEdit *mark_text_ = nullptr, *note_text_ = nullptr;
  std::vector<QLabel*> tile_images_, tile_captions_;
  QStackedWidget* view_stack_ = nullptr;
  SceneView* scene_ = nullptr;
  QLabel* map_ = nullptr;
  QLabel* pick_ = nullptr;
  QComboBox* section_ = nullptr;
  QComboBox* colour_ = nullptr;
  ChartWidget *diameter_chart_ = nullptr, *drift_chart_ = nullptr;
  QLabel* drift_text_ = nullptr;
  QTableWidget* events_ = nullptr;
  QSlider* slider_ = nullptr;
  QLabel* slider_label_ = nullptr;
  QSplitter *main_split_ = nullptr, *body_split_ = nullptr;
};

}  // namespace tubescope::console
