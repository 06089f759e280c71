#include "app/console/console_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSplitter>
#include <QStackedWidget>
#include <QStatusBar>
#include <QTableWidget>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <fmt/core.h>

#include "app/console/chart_widget.h"
#include "app/console/display_thread.h"
#include "core/record/test_record.h"
#include "core/util/log.h"

namespace tubescope::console {
namespace {

using Clock = std::chrono::steady_clock;

QImage ToQImage(const cv::Mat& bgr) {
  if (bgr.empty()) return {};
  return QImage(bgr.data, bgr.cols, bgr.rows, static_cast<int>(bgr.step), QImage::Format_BGR888)
      .copy();
}

QColor LightColor(Light l) {
  return l == Light::kGreen   ? QColor(40, 160, 60)
         : l == Light::kAmber ? QColor(230, 150, 0)
                              : QColor(210, 30, 30);
}

const char* ModeName(Mode m) {
  return m == Mode::kLive ? "live" : m == Mode::kFollow ? "follow" : "record";
}

// Distinct colours for the pairs' drift curves.
const unsigned char kPairRgb[][3] = {{0, 90, 200}, {200, 40, 40}, {0, 150, 80}, {150, 80, 200}};

}  // namespace

ConsoleWindow::ConsoleWindow(EngineOptions engine, WindowOptions options, QWidget* parent)
    : QMainWindow(parent), options_(options) {
  const Mode mode = engine.mode;
  const std::filesystem::path dir = engine.record_dir;
  // The display thread first: the engine's threads notify it (it reads the record lazily).
  display_ = std::make_unique<DisplayThread>(
      dir, [this](Snapshot s, std::optional<Clock::time_point> measured) {
        const double t0 =
            measured
                ? std::chrono::duration<double, std::milli>(measured->time_since_epoch()).count()
                : -1.;
        if (t0 >= 0.) {
          log::Debug(
              "console: snapshot read {:.1f} ms after the store",
              std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count() -
                  t0);
        }
        QMetaObject::invokeMethod(
            this, [this, s = std::move(s), t0]() mutable { Apply(std::move(s), t0); },
            Qt::QueuedConnection);
      });
  engine_ = std::make_unique<Engine>(std::move(engine),
                                     [this](const EngineEvent& e) { OnEngineEvent(e); });
  setWindowTitle(QString::fromStdString(
      fmt::format("TubeScope console - {} ({})", std::filesystem::absolute(dir).filename().string(),
                  ModeName(mode))));
  BuildLayout();
  Refresh();
  RunGoNoGo();
}

ConsoleWindow::~ConsoleWindow() {
  // The display thread's jobs use the engine, and the engine's threads notify the display
  // thread until they end: stop the display first, then the engine, then free the display.
  display_->Stop();
  engine_.reset();
  display_.reset();
}

void ConsoleWindow::BuildLayout() {
  auto* central = new QWidget(this);
  auto* v = new QVBoxLayout(central);
  banner_ = new QLabel(central);
  banner_->setObjectName("banner");
  banner_->setStyleSheet(
      "QLabel { background: rgb(200,20,20); color: white; font-weight: bold; padding: 6px; }");
  banner_->setWordWrap(true);
  banner_->hide();
  v->addWidget(banner_);
  v->addLayout(BuildTop(central));

  body_split_ = new QSplitter(Qt::Vertical, central);
  body_split_->setObjectName("body_split");
  main_split_ = new QSplitter(Qt::Horizontal, body_split_);
  main_split_->setObjectName("main_split");
  const TestRecord record = TestRecord::Open(engine_->options().record_dir);
  QWidget* tiles = BuildTiles(main_split_, record.rig());
  QWidget* view = BuildView(main_split_);
  QWidget* charts = BuildCharts(main_split_, record.rig());
  main_split_->addWidget(tiles);
  main_split_->addWidget(view);
  main_split_->addWidget(charts);
  main_split_->setStretchFactor(0, 3);
  main_split_->setStretchFactor(1, 3);
  main_split_->setStretchFactor(2, 3);

  QWidget* log_box = BuildLog(body_split_);
  body_split_->addWidget(main_split_);
  body_split_->addWidget(log_box);
  body_split_->setStretchFactor(0, 4);
  body_split_->setStretchFactor(1, 1);
  v->addWidget(body_split_, 1);
  setCentralWidget(central);
  status_ = new QLabel(this);
  status_->setObjectName("status");
  statusBar()->addWidget(status_, 1);
  RestoreLayout();
}

QLayout* ConsoleWindow::BuildTop(QWidget* central) {
  auto* top = new QHBoxLayout;
  auto* checks_box = new QGroupBox("Go / no-go", central);
  auto* cl = new QVBoxLayout(checks_box);
  checks_ = new QTreeWidget(checks_box);
  checks_->setObjectName("gonogo");
  checks_->setColumnCount(3);
  checks_->setHeaderLabels({"check", "state", "reason"});
  checks_->setRootIsDecorated(false);
  checks_->header()->setStretchLastSection(true);
  checks_->setMinimumHeight(150);
  cl->addWidget(checks_);
  top->addWidget(checks_box, 3);
  auto* controls = new QGroupBox("Controls", central);
  BuildControls(controls);
  top->addWidget(controls, 2);
  return top;
}

QWidget* ConsoleWindow::BuildTiles(QWidget* parent, const Rig& rig) {
  auto* tiles = new QWidget(parent);
  tiles->setObjectName("tiles");
  auto* grid = new QGridLayout(tiles);
  int i = 0;
  for (const Camera& c : rig.cameras) {
    auto* box = new QWidget(tiles);
    auto* bl = new QVBoxLayout(box);
    bl->setContentsMargins(2, 2, 2, 2);
    auto* img = new QLabel(box);
    img->setObjectName(QString::fromStdString("tile_" + c.id));
    img->setMinimumSize(240, 180);
    img->setAlignment(Qt::AlignCenter);
    img->setStyleSheet("QLabel { background: rgb(30,30,30); }");
    auto* cap = new QLabel(QString::fromStdString(c.id), box);
    cap->setObjectName(QString::fromStdString("tile_caption_" + c.id));
    cap->setWordWrap(true);
    bl->addWidget(img, 1);
    bl->addWidget(cap);
    grid->addWidget(box, i / 2, i % 2);
    tile_images_.push_back(img);
    tile_captions_.push_back(cap);
    ++i;
  }
  return tiles;
}

QWidget* ConsoleWindow::BuildView(QWidget* parent) {
  auto* view = new QWidget(parent);
  auto* vl = new QVBoxLayout(view);
  view_stack_ = new QStackedWidget(view);
  scene_ = new SceneView(view_stack_);
  map_ = new QLabel(view_stack_);
  map_->setObjectName("radial_map");
  map_->setAlignment(Qt::AlignCenter);
  map_->setStyleSheet("QLabel { background: white; }");
  view_stack_->addWidget(scene_);
  view_stack_->addWidget(map_);
  vl->addWidget(view_stack_, 1);
  auto* vrow = new QHBoxLayout;
  toggle_map_ = new QPushButton("Unwrapped map (Ctrl+U)", view);
  toggle_map_->setObjectName("toggle_map");
  toggle_map_->setCheckable(true);
  toggle_map_->setShortcut(QKeySequence("Ctrl+U"));
  connect(toggle_map_, &QPushButton::toggled, this, [this](bool on) { ShowRadialMap(on); });
  pick_ = new QLabel("click the surface: height, angle, deviation", view);
  pick_->setObjectName("pick");
  colour_ = new QComboBox(view);
  colour_->setObjectName("colour");
  colour_->setToolTip(
      "What the 3D view is coloured by (strain and displacement: the frame's "
      "field, grey where no material point was followed)");
  for (MeshQuantity q : MeshQuantities()) {
    colour_->addItem(QString::fromStdString(Describe(q)), static_cast<int>(q));
  }
  connect(colour_, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          [this](int) { ShowMesh(); });
  vrow->addWidget(colour_);
  vrow->addWidget(toggle_map_);
  vrow->addWidget(pick_, 1);
  vl->addLayout(vrow);
  connect(scene_, &SceneView::Picked, this, [this](const PickInfo& p) { OnPick(p); });
  return view;
}

QWidget* ConsoleWindow::BuildCharts(QWidget* parent, const Rig& rig) {
  auto* charts = new QWidget(parent);
  auto* chl = new QVBoxLayout(charts);
  section_ = new QComboBox(charts);
  section_->setObjectName("section");
  for (double h : rig.specimen.sections_mm) {
    section_->addItem(QString::fromStdString(fmt::format("section {:g} mm", h)));
  }
  connect(section_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int) { ApplyCharts(); });
  diameter_chart_ = new ChartWidget("Diameter", "time (s)", "diameter (mm)", charts);
  diameter_chart_->setObjectName("chart_diameter");
  drift_chart_ = new ChartWidget("Rig drift (stagger shift)", "time (s)", "|shift| (mm)", charts);
  drift_chart_->setObjectName("chart_drift");
  drift_text_ = new QLabel(charts);
  drift_text_->setObjectName("drift_text");
  drift_text_->setWordWrap(true);
  chl->addWidget(section_);
  chl->addWidget(diameter_chart_, 3);
  chl->addWidget(drift_chart_, 2);
  chl->addWidget(drift_text_);
  return charts;
}

QWidget* ConsoleWindow::BuildLog(QWidget* parent) {
  auto* log_box = new QWidget(parent);
  auto* ll = new QVBoxLayout(log_box);
  events_ = new QTableWidget(0, 5, log_box);
  events_->setObjectName("events");
  events_->setHorizontalHeaderLabels({"time (UTC)", "frame", "kind", "pair", "message"});
  events_->horizontalHeader()->setStretchLastSection(true);
  events_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  ll->addWidget(events_, 1);
  ll->addLayout(BuildNoteRow(log_box));
  auto* slider_row = new QHBoxLayout;
  slider_ = new QSlider(Qt::Horizontal, log_box);
  slider_->setObjectName("time_slider");
  slider_label_ = new QLabel(log_box);
  slider_label_->setObjectName("time_label");
  slider_row->addWidget(slider_, 1);
  slider_row->addWidget(slider_label_);
  ll->addLayout(slider_row);
  const bool replay = engine_->options().mode == Mode::kRecord;
  slider_->setVisible(replay);
  slider_label_->setVisible(replay);
  connect(slider_, &QSlider::valueChanged, this, [this](int index) {
    if (index >= 0 && index < static_cast<int>(snapshot_.done_frames.size())) {
      Refresh(snapshot_.done_frames[static_cast<std::size_t>(index)].first);
    }
  });
  return log_box;
}

QLayout* ConsoleWindow::BuildNoteRow(QWidget* log_box) {
  auto* note_row = new QHBoxLayout;
  note_text_ = new QLineEdit(log_box);
  note_text_->setObjectName("note_text");
  note_text_->setPlaceholderText("a note for the log (Ctrl+L to type, Enter to add)");
  add_note_ = new QPushButton("Add note", log_box);
  add_note_->setObjectName("add_note");
  auto add_note = [this] {
    if (note_text_->text().trimmed().isEmpty()) return;
    engine_->Note(note_text_->text().trimmed().toStdString(), ShownFrame());
    note_text_->clear();
    Refresh(ShownFrame());
  };
  connect(add_note_, &QPushButton::clicked, this, add_note);
  connect(note_text_, &QLineEdit::returnPressed, this, add_note);
  auto* focus_note = new QAction(this);
  focus_note->setShortcut(QKeySequence("Ctrl+L"));
  connect(focus_note, &QAction::triggered, this, [this] { note_text_->setFocus(); });
  addAction(focus_note);
  note_row->addWidget(note_text_, 1);
  note_row->addWidget(add_note_);
  return note_row;
}

// The window's geometry, splitters, section and map toggle as the user left them.
void ConsoleWindow::RestoreLayout() {
  QSettings settings("TubeScope", "console");
  if (!restoreGeometry(settings.value("geometry").toByteArray())) resize(1500, 1000);
  main_split_->restoreState(settings.value("main_split").toByteArray());
  body_split_->restoreState(settings.value("body_split").toByteArray());
  section_->setCurrentIndex(std::max(0, settings.value("section", 0).toInt()));
  toggle_map_->setChecked(settings.value("radial_map", false).toBool());
  ApplyControls();
}

void ConsoleWindow::BuildControls(QWidget* box) {
  auto* g = new QGridLayout(box);
  start_ = new QPushButton("Start (F5)", box);
  start_->setObjectName("start");
  start_->setShortcut(QKeySequence(Qt::Key_F5));
  pause_ = new QPushButton("Pause (F6)", box);
  pause_->setObjectName("pause");
  pause_->setShortcut(QKeySequence(Qt::Key_F6));
  stop_ = new QPushButton("Stop (F8)", box);
  stop_->setObjectName("stop");
  stop_->setShortcut(QKeySequence(Qt::Key_F8));
  connect(start_, &QPushButton::clicked, this, [this] {
    if (!start_->isEnabled()) return;
    engine_->Start();
  });
  connect(pause_, &QPushButton::clicked, this, [this] { engine_->Pause(); });
  connect(stop_, &QPushButton::clicked, this, [this] { engine_->Stop(); });
  interval_ = new QDoubleSpinBox(box);
  interval_->setObjectName("interval");
  interval_->setRange(0.2, 3600.);
  interval_->setDecimals(1);
  interval_->setSuffix(" s");
  interval_->setValue(engine_->interval_s());
  connect(interval_, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          [this](double s) { engine_->SetInterval(s); });
  mark_text_ = new QLineEdit(box);
  mark_text_->setObjectName("mark_text");
  mark_text_->setPlaceholderText("e.g. peak of cycle 5");
  mark_ = new QPushButton("Mark shot (Ctrl+M)", box);
  mark_->setObjectName("mark");
  mark_->setShortcut(QKeySequence("Ctrl+M"));
  connect(mark_, &QPushButton::clicked, this, [this] {
    const QString text = mark_text_->text().trimmed();
    if (engine_->Mark(text.isEmpty() ? "mark" : text.toStdString(), ShownFrame())) {
      mark_text_->clear();
    }
    Refresh(ShownFrame());
  });
  override_ = new QPushButton("Override...", box);
  override_->setObjectName("override");
  connect(override_, &QPushButton::clicked, this, [this] {
    bool ok = false;
    const QString reason =
        QInputDialog::getText(this, "Start despite red checks",
                              "Why (this goes into the event log):", QLineEdit::Normal, "", &ok);
    if (ok) Override(reason);
  });
  recheck_ = new QPushButton("Re-check", box);
  recheck_->setObjectName("recheck");
  connect(recheck_, &QPushButton::clicked, this, [this] { RunGoNoGo(); });
  g->addWidget(start_, 0, 0);
  g->addWidget(pause_, 0, 1);
  g->addWidget(stop_, 0, 2);
  g->addWidget(new QLabel("interval", box), 1, 0);
  g->addWidget(interval_, 1, 1);
  g->addWidget(recheck_, 1, 2);
  g->addWidget(mark_text_, 2, 0, 1, 2);
  g->addWidget(mark_, 2, 2);
  g->addWidget(override_, 3, 2);
}

std::optional<int> ConsoleWindow::ShownFrame() const {
  if (engine_->options().mode != Mode::kRecord || snapshot_.cursor_time_s < 0.) return std::nullopt;
  return snapshot_.view_frame;
}

void ConsoleWindow::Refresh(std::optional<int> at_frame) {
  LiveHealth health;
  {
    std::lock_guard<std::mutex> lock(health_mutex_);
    health = health_;
  }
  display_->Refresh(at_frame, std::nullopt, std::move(health));
}

void ConsoleWindow::OnEngineEvent(const EngineEvent& e) {  // on the engine's threads
  LiveHealth health;
  {
    std::lock_guard<std::mutex> lock(health_mutex_);
    if (e.kind == EngineEvent::kShot && !e.health.empty()) health_ = e.health;
    health = health_;
  }
  if (e.kind == EngineEvent::kShot || e.kind == EngineEvent::kMeasured) {
    ShotImages images;
    if (e.kind == EngineEvent::kShot && !e.images.empty()) images = {e.frame, e.images};
    display_->Refresh(std::nullopt,
                      e.kind == EngineEvent::kMeasured ? std::optional(e.at) : std::nullopt,
                      std::move(health), std::move(images));
    return;
  }
  const std::string message = e.message;
  const bool error = e.kind == EngineEvent::kError;
  QMetaObject::invokeMethod(
      this,
      [this, message, error] {
        engine_message_ = error ? "ERROR: " + message : message;
        ApplyControls();
      },
      Qt::QueuedConnection);
  display_->Refresh(std::nullopt, std::nullopt, std::move(health));
}

void ConsoleWindow::RunGoNoGo() {
  go_no_go_done_ = false;
  checks_->clear();
  checks_->addTopLevelItem(new QTreeWidgetItem({"checking...", "", "test shot, cameras, disk"}));
  const Mode mode = engine_->options().mode;
  display_->Run([this, mode] {
    GoNoGoInputs in;
    in.planned_shots =
        engine_->options().count > 0 ? engine_->options().count : options_.planned_shots;
    if (mode == Mode::kLive && options_.check_cameras) in.discovered = ListCameras();
    in.shot = engine_->GoNoGoShot();
    const TestRecord record = TestRecord::Open(engine_->options().record_dir);
    auto items = EvaluateGoNoGo(engine_->options().record_dir, record.rig(), in);
    QMetaObject::invokeMethod(
        this, [this, items = std::move(items)]() mutable { ApplyGoNoGo(std::move(items)); },
        Qt::QueuedConnection);
  });
}

void ConsoleWindow::ApplyGoNoGo(std::vector<GoNoGoItem> items) {
  go_no_go_ = std::move(items);
  go_no_go_done_ = true;
  checks_->clear();
  for (const GoNoGoItem& i : go_no_go_) {
    auto* row = new QTreeWidgetItem({QString::fromStdString(i.name),
                                     QString::fromStdString(ToString(i.light)),
                                     QString::fromStdString(i.reason)});
    row->setBackground(1, LightColor(i.light));
    row->setForeground(1, Qt::white);
    row->setToolTip(2, QString::fromStdString(i.reason));
    checks_->addTopLevelItem(row);
  }
  checks_->resizeColumnToContents(0);
  ApplyControls();
}

void ConsoleWindow::Override(const QString& reason) {
  if (reason.trimmed().isEmpty()) return;  // an override needs a reason
  std::string red;
  for (const GoNoGoItem& i : go_no_go_) {
    if (i.light == Light::kRed) red += (red.empty() ? "" : ", ") + i.name;
  }
  engine_->Note("go/no-go override (red: " + (red.empty() ? std::string("none") : red) +
                "): " + reason.trimmed().toStdString());
  overridden_ = true;
  ApplyControls();
  Refresh();
}

void ConsoleWindow::ApplyControls() {
  const RunState s = engine_->state();
  const bool acquiring = engine_->options().mode != Mode::kRecord;
  const bool go = go_no_go_done_ && (StartAllowed(go_no_go_) || overridden_);
  start_->setEnabled(acquiring && go && (s == RunState::kIdle || s == RunState::kPaused));
  pause_->setEnabled(acquiring && s == RunState::kRunning);
  stop_->setEnabled(acquiring &&
                    (s == RunState::kRunning || s == RunState::kPaused || s == RunState::kIdle));
  interval_->setEnabled(engine_->options().mode == Mode::kLive && s != RunState::kStopped);
  override_->setEnabled(go_no_go_done_ && !StartAllowed(go_no_go_) && !overridden_ && acquiring);
  recheck_->setEnabled(s != RunState::kRunning);
  std::string text = fmt::format("{}  |  shots {}  measured {}  failed {}",
                                 acquiring ? ToString(s) : "finished record", snapshot_.shots,
                                 snapshot_.measured, snapshot_.failed);
  if (!snapshot_.cycle.empty())
    text += "  |  frame " + std::to_string(snapshot_.view_frame) + ": " + snapshot_.cycle;
  if (!snapshot_.instruments.empty()) text += "  |  " + snapshot_.instruments;
  if (last_update_ms_ >= 0.)
    text += fmt::format("  |  shown {:.0f} ms after storing", last_update_ms_);
  if (!engine_message_.empty() && engine_message_ != ToString(s)) text += "  |  " + engine_message_;
  status_->setText(QString::fromStdString(text));
}

void ConsoleWindow::Apply(Snapshot s, double measured_at_ms) {
  const int previous_view = snapshot_.view_frame;
  snapshot_ = std::move(s);
  const auto t0 = Clock::now();
  ApplyTiles();
  const auto t1 = Clock::now();
  if (snapshot_.mesh &&
      (snapshot_.view_frame != previous_view || snapshot_.field != shown_field_)) {
    ShowMesh();
    if (!snapshot_.radial_map.empty()) {
      map_->setPixmap(QPixmap::fromImage(ToQImage(snapshot_.radial_map))
                          .scaled(map_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
    }
  }
  const auto t2 = Clock::now();
  ApplyCharts();
  ApplyEvents();
  ApplyBanner();
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  log::Debug("console: applied: tiles {:.1f} ms, 3D + map {:.1f} ms, charts + log {:.1f} ms",
             ms(t0, t1), ms(t1, t2), ms(t2, Clock::now()));
  if (engine_->options().mode == Mode::kRecord) {
    const QSignalBlocker block(slider_);
    const int n = static_cast<int>(snapshot_.done_frames.size());
    slider_->setRange(0, std::max(0, n - 1));
    if (snapshot_.cursor_time_s < 0. && n > 0) slider_->setValue(n - 1);
    slider_label_->setText(QString::fromStdString(
        fmt::format("frame {}  t = {:g} s", snapshot_.view_frame, snapshot_.view_time_s)));
  }
  if (measured_at_ms >= 0.) {
    const double now =
        std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
    last_update_ms_ = now - measured_at_ms;
    update_ms_.push_back(last_update_ms_);
    log::Debug("console: frame {} shown {:.1f} ms after the store", snapshot_.view_frame,
               last_update_ms_);
  }
  applied_measured_ = snapshot_.measured;
  ApplyControls();
  emit SnapshotApplied();
}

void ConsoleWindow::ApplyTiles() {
  for (std::size_t i = 0; i < snapshot_.tiles.size() && i < tile_images_.size(); ++i) {
    const CameraTile& t = snapshot_.tiles[i];
    if (!t.image.empty()) {
      tile_images_[i]->setPixmap(
          QPixmap::fromImage(ToQImage(t.image))
              .scaled(tile_images_[i]->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
    }
    std::string state = t.up ? "connected" : "DOWN";
    if (t.failures > 0 || t.reconnects > 0) {
      state += fmt::format(" ({} missed, {} reconnects)", t.failures, t.reconnects);
    }
    tile_captions_[i]->setText(QString::fromStdString(
        fmt::format("{} ({})  shot {}  |  {:.2f} % saturated, mean {:.0f}  |  focus {:.0f}  |  {}",
                    t.id, t.serial, t.frame, 100. * t.figures.saturated_share, t.figures.mean,
                    t.figures.focus, state)));
    tile_captions_[i]->setStyleSheet(t.up ? "" : "QLabel { color: rgb(200,20,20); }");
  }
}

void ConsoleWindow::ApplyCharts() {
  const int i = section_->currentIndex();
  if (i >= 0 && i < static_cast<int>(snapshot_.diameters.size())) {
    const SectionChart& c = snapshot_.diameters[static_cast<std::size_t>(i)];
    diameter_chart_->SetSeries(c.series, {"uncorrected"}, snapshot_.cursor_time_s);
  }
  std::vector<ChartSeries> drift;
  std::string text;
  for (std::size_t p = 0; p < snapshot_.drift.size(); ++p) {
    const PairDrift& d = snapshot_.drift[p];
    ChartSeries cs{"pair " + d.pair, d.t_s, d.shift_mm};
    for (int k = 0; k < 3; ++k) cs.rgb[k] = kPairRgb[p % 4][k];
    drift.push_back(std::move(cs));
    text += fmt::format("{}pair {}: shift {:+.2f}, {:+.2f} mm{}", text.empty() ? "" : "\n", d.pair,
                        d.px_mm, d.pz_mm, d.alarm ? "  ALARM" : "");
  }
  drift_chart_->SetSeries(std::move(drift), {}, snapshot_.cursor_time_s);
  drift_text_->setText(QString::fromStdString(text));
}

void ConsoleWindow::ApplyEvents() {
  if (events_->rowCount() == static_cast<int>(snapshot_.events.size())) return;
  events_->setRowCount(static_cast<int>(snapshot_.events.size()));
  for (std::size_t r = 0; r < snapshot_.events.size(); ++r) {
    const Event& e = snapshot_.events[r];
    const QStringList cells = {QString::fromStdString(e.utc),
                               e.frame ? QString::number(*e.frame) : QString(),
                               QString::fromStdString(ToString(e.kind)),
                               QString::fromStdString(e.pair), QString::fromStdString(e.message)};
    for (int c = 0; c < cells.size(); ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      if (e.kind == EventKind::kAlarm || e.kind == EventKind::kFrameFailed) {
        item->setForeground(QColor(200, 20, 20));
      }
      events_->setItem(static_cast<int>(r), c, item);
    }
  }
  events_->resizeColumnsToContents();
  events_->scrollToBottom();
}

void ConsoleWindow::ApplyBanner() {
  std::string text;
  for (const std::string& a : snapshot_.alarms) text += (text.empty() ? "ALARM " : "\nALARM ") + a;
  banner_->setText(QString::fromStdString(text));
  banner_->setVisible(!text.empty());
}

bool ConsoleWindow::banner_shown() const { return banner_->isVisible(); }
QString ConsoleWindow::banner_text() const { return banner_->text(); }

void ConsoleWindow::ShowMesh() {
  if (!snapshot_.mesh) return;
  const auto q = static_cast<MeshQuantity>(colour_->currentData().toInt());
  const MeshValues values = ValuesOnMesh(*snapshot_.mesh, q, snapshot_.field.get());
  std::string caption =
      fmt::format("frame {}  t = {:g} s", snapshot_.view_frame, snapshot_.view_time_s);
  if (q != MeshQuantity::kDeviation) {
    caption += "   " + Describe(q) +
               (snapshot_.field ? values.measured > 0 ? "" : " (none measured on this mesh)"
                                : " (no field for this frame)");
  }
  scene_->SetMesh(snapshot_.mesh, values, snapshot_.sections_mm, snapshot_.range_mm, caption);
  shown_field_ = snapshot_.field;
}

void ConsoleWindow::SetColour(MeshQuantity q) {
  colour_->setCurrentIndex(colour_->findData(static_cast<int>(q)));
}

void ConsoleWindow::OnPick(PickInfo pick) {
  std::string text = "no surface under the cursor";
  if (pick.hit) {
    text = fmt::format("height {:.1f} mm   angle {:.1f} deg   deviation {:+.2f} mm", pick.height_mm,
                       pick.angle_deg, pick.deviation_mm);
    const MeshValues& v = scene_->values();
    if (v.quantity != MeshQuantity::kDeviation) {
      text += std::isfinite(pick.value) ? fmt::format("   {} {:+.{}f} {}", Describe(v.quantity),
                                                      pick.value, v.unit == "mm" ? 3 : 0, v.unit)
                                        : "   " + Describe(v.quantity) + ": not measured here";
    }
  }
  pick_->setText(QString::fromStdString(text));
}

PickInfo ConsoleWindow::PickAt(int x, int y) { return scene_->Pick(x, y); }
QImage ConsoleWindow::Grab3D() { return scene_->Grab(); }

void ConsoleWindow::ShowRadialMap(bool on) {
  view_stack_->setCurrentIndex(on ? 1 : 0);
  if (toggle_map_->isChecked() != on) toggle_map_->setChecked(on);
  if (on && !snapshot_.radial_map.empty()) {
    map_->setPixmap(QPixmap::fromImage(ToQImage(snapshot_.radial_map))
                        .scaled(map_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
  }
}

void ConsoleWindow::SeekFrame(int frame) {
  for (std::size_t i = 0; i < snapshot_.done_frames.size(); ++i) {
    if (snapshot_.done_frames[i].first == frame) slider_->setValue(static_cast<int>(i));
  }
  Refresh(frame);
}

void ConsoleWindow::closeEvent(QCloseEvent* event) {
  QSettings settings("TubeScope", "console");
  settings.setValue("geometry", saveGeometry());
  settings.setValue("main_split", main_split_->saveState());
  settings.setValue("body_split", body_split_->saveState());
  settings.setValue("section", section_->currentIndex());
  settings.setValue("radial_map", toggle_map_->isChecked());
  QMainWindow::closeEvent(event);
}

}  // namespace tubescope::console
