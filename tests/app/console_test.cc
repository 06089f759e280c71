// The operator console, a real window under Xvfb driven by QTest:
// * a processed record (replay mode): the go/no-go list, the tiles, the charts and the 3D
//   view are read off the widgets and their pixels, the time slider steps back, picking,
//   the unwrapped map, marks and notes land in the event log, the layout is kept;
// * live: `tubescope fake-cameras` serves the three-frame record (pair B knocked 4 mm from
//   its frame 1 on) over GigE Vision on loopback; the console's test shot passes the
//   go/no-go list, Start takes 6 shots, every one is measured, the drift banner goes up,
//   and the window shows each measured frame within 100 ms of it being stored;
// * follow: shots appear in a record as another process writes them; each is measured here.
#include <gtest/gtest.h>

#include <QApplication>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QTableWidget>
#include <QtTest/QTest>

#include <cstdlib>
#include <sstream>
#include <thread>

#include <fmt/core.h>

#include "acquisition/live/shot_recorder.h"
#include "acquisition/sim/sim_rig.h"
#include "app/console/chart_widget.h"
#include "app/console/console_app.h"
#include "app/console/console_window.h"
#include "core/database/event_store.h"
#include "core/record/rig.h"
#include "tests/acquisition/live_test_support.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope::console {
namespace {
namespace fs = std::filesystem;

class Console : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The window keeps its layout in QSettings: a folder of the test's own, not the user's.
    static testing::TempDir config;
    setenv("XDG_CONFIG_HOME", config.path().c_str(), 1);
    PrepareQtForVtk();
    static int argc = 1;
    static char name[] = "tubescope_console_tests";
    static char* argv[] = {name, nullptr};
    app_ = new QApplication(argc, argv);
    QApplication::setOrganizationName("TubeScope");
    QApplication::setApplicationName("console");
  }
  static void TearDownTestSuite() {
    delete app_;
    app_ = nullptr;
  }
  static QApplication* app_;
};
QApplication* Console::app_ = nullptr;

// Pixels of `image` within `tol` of the colour (r, g, b).
int CountColour(const QImage& image, int r, int g, int b, int tol = 40) {
  int n = 0;
  const QImage im = image.convertToFormat(QImage::Format_RGB888);
  for (int y = 0; y < im.height(); ++y) {
    const uchar* row = im.constScanLine(y);
    for (int x = 0; x < im.width(); ++x) {
      n += std::abs(row[3 * x] - r) <= tol && std::abs(row[3 * x + 1] - g) <= tol &&
           std::abs(row[3 * x + 2] - b) <= tol;
    }
  }
  return n;
}

// Pixels far from grey (the deviation colour map), and pixels brighter than `level`.
int CountColoured(const QImage& image) {
  int n = 0;
  const QImage im = image.convertToFormat(QImage::Format_RGB888);
  for (int y = 0; y < im.height(); ++y) {
    const uchar* row = im.constScanLine(y);
    for (int x = 0; x < im.width(); ++x) n += std::abs(row[3 * x] - row[3 * x + 2]) > 60;
  }
  return n;
}
double MeanGrey(const QImage& image) {
  const QImage im = image.convertToFormat(QImage::Format_Grayscale8);
  double sum = 0.;
  for (int y = 0; y < im.height(); ++y) {
    for (int x = 0; x < im.width(); ++x) sum += im.constScanLine(y)[x];
  }
  return sum / std::max(1, im.width() * im.height());
}

// The part of a grabbed window image that `widget` covers.
QImage Region(const QImage& window_image, ConsoleWindow& w, const QString& name) {
  auto* widget = w.findChild<QWidget*>(name);
  if (!widget) return {};
  return window_image.copy(QRect(widget->mapTo(&w, QPoint(0, 0)), widget->size()));
}

const GoNoGoItem* Find(const std::vector<GoNoGoItem>& items, const std::string& name) {
  for (const GoNoGoItem& i : items) {
    if (i.name == name) return &i;
  }
  return nullptr;
}

// The corrected diameter curve's colour (reports/chart.h kCorrectedRgb) in the chart.
int CorrectedPixels(ConsoleWindow& w) {
  auto* chart = w.findChild<ChartWidget*>("chart_diameter");
  const QImage im = chart->grab().toImage();
  return CountColour(im, kCorrectedRgb[0], kCorrectedRgb[1], kCorrectedRgb[2]);
}

// The replayed record's go/no-go list, controls and status bar (frame 2 is the first cycle's
// pull peak: the last of 3, the full 15 mm; the simulator's hysteretic force there,
// SimRig::LateralForce).
void CheckReplayGoNoGo(ConsoleWindow& w) {
  // Go/no-go: every item, and why. The simulator's calibration has no `calibrate` run.
  ASSERT_EQ(w.go_no_go().size(), 7u);
  EXPECT_EQ(Find(w.go_no_go(), "calibration")->light, Light::kAmber);
  EXPECT_EQ(Find(w.go_no_go(), "exposure")->light, Light::kGreen)
      << Find(w.go_no_go(), "exposure")->reason;
  EXPECT_EQ(Find(w.go_no_go(), "focus")->light, Light::kGreen)
      << Find(w.go_no_go(), "focus")->reason;
  EXPECT_EQ(Find(w.go_no_go(), "disk space")->light, Light::kGreen);
  // A finished record: nothing to start.
  EXPECT_FALSE(w.findChild<QPushButton*>("start")->isEnabled());
  const std::string status = w.findChild<QLabel*>("status")->text().toStdString();
  const sim::SimRig truth(testing::ThreeFrameConfig());
  const double force = truth.LateralForce({truth.TimestampAt(2)}).front();
  EXPECT_NE(status.find(fmt::format("frame 2: cycle 1 pull -15.00 mm, {:.1f} kN", force)),
            std::string::npos)
      << status;
  EXPECT_NE(status.find("G45 "), std::string::npos) << status;
  EXPECT_NE(status.find(" µε"), std::string::npos) << "a gauge with a value: " << status;
}

// The camera tiles, the charts and the drift banner of the replayed record's last frame.
void CheckReplayPanels(ConsoleWindow& w) {
  // Tiles: four images of the latest shot, the specimen bright in a dark lab.
  const Snapshot& s = w.snapshot();
  ASSERT_EQ(s.tiles.size(), 4u);
  for (const CameraTile& t : s.tiles) {
    EXPECT_EQ(t.frame, 2);
    auto* label = w.findChild<QLabel*>(QString::fromStdString("tile_" + t.id));
    ASSERT_NE(label, nullptr);
    const QImage im = label->pixmap(Qt::ReturnByValue).toImage();
    EXPECT_GT(im.width(), 200) << t.id;
    EXPECT_GT(MeanGrey(im), 20.) << t.id;
    EXPECT_GT(t.figures.focus, 20.) << t.id;
    EXPECT_LT(t.figures.saturated_share, 0.001) << t.id;
  }

  // Charts: each section's corrected curve over the 3 frames, drawn; pair B's shift.
  ASSERT_FALSE(s.sections_mm.empty());
  ASSERT_EQ(s.diameters.size(), s.sections_mm.size());
  for (const SectionChart& c : s.diameters) {
    ASSERT_GE(c.series.size(), 2u);
    EXPECT_EQ(c.series[1].name, "corrected");
    EXPECT_EQ(c.series[1].x.size(), 3u);
  }
  EXPECT_GT(CorrectedPixels(w), 40);
  ASSERT_EQ(s.drift.size(), 1u);
  EXPECT_EQ(s.drift[0].pair, "B");
  EXPECT_GT(s.drift[0].shift_mm.back(), 3.);

  // The drift banner: pair B sits 4 mm from its calibrated place since frame 1.
  EXPECT_TRUE(w.banner_shown());
  EXPECT_TRUE(w.banner_text().contains("pair B has moved")) << w.banner_text().toStdString();
  EXPECT_GT(CountColour(w.findChild<QLabel*>("banner")->grab().toImage(), 200, 20, 20), 500);
}

// The 3D view, picking, the unwrapped map and the slider back to frame 0.
void CheckReplayViewAndSlider(ConsoleWindow& w) {
  // 3D view: the mesh in the report's diverging colours fills a good part of the view.
  const QImage view = w.Grab3D();
  EXPECT_GT(view.width(), 300);
  EXPECT_GT(CountColoured(view), 2000);
  const QImage whole = GrabWindow(w);
  ASSERT_FALSE(whole.isNull());
  if (const char* out = std::getenv("TUBESCOPE_CONSOLE_SCREENSHOT")) whole.save(out);

  // Picking at the view's centre hits the tube within its height.
  auto* gl = w.findChild<QWidget*>("view3d");
  const PickInfo pick = w.PickAt(gl->width() / 2, gl->height() / 2);
  EXPECT_TRUE(pick.hit);
  EXPECT_GT(pick.height_mm, 0.);
  EXPECT_LT(pick.height_mm, 700.);
  EXPECT_TRUE(w.findChild<QLabel*>("pick")->text().startsWith("height"));

  // Coloured by the frame's hoop strain (the field `process` made): red and blue where points
  // were followed, the "not measured" grey elsewhere; a pick reads the strain; back to the
  // deviation.
  ASSERT_TRUE(w.snapshot().field);
  w.SetColour(MeshQuantity::kHoopStrain);
  QTest::qWait(50);
  const QImage hoop = w.Grab3D();
  std::printf("console hoop strain colouring: %d coloured pixels (deviation %d)\n",
              CountColoured(hoop), CountColoured(view));
  EXPECT_GT(CountColoured(hoop), 1000);
  EXPECT_NE(hoop, view);
  w.PickAt(gl->width() / 2, gl->height() / 2);
  EXPECT_TRUE(w.findChild<QLabel*>("pick")->text().contains("hoop strain"))
      << w.findChild<QLabel*>("pick")->text().toStdString();
  if (const char* out = std::getenv("TUBESCOPE_CONSOLE_SCREENSHOT_HOOP")) GrabWindow(w).save(out);
  w.SetColour(MeshQuantity::kDeviation);
  QTest::qWait(50);
  const QImage back = w.Grab3D();
  EXPECT_NE(back, hoop);
  EXPECT_GT(CountColoured(back), 2000);

  // The unwrapped radial map.
  w.ShowRadialMap(true);
  QTest::qWait(50);
  const QImage map = w.findChild<QLabel*>("radial_map")->pixmap(Qt::ReturnByValue).toImage();
  EXPECT_GT(map.width(), 200);
  w.ShowRadialMap(false);

  // The time slider back to frame 0: one point per curve, no alarm yet.
  w.SeekFrame(0);
  ASSERT_TRUE(QTest::qWaitFor([&] { return w.snapshot().view_frame == 0; }, 10000));
  EXPECT_EQ(w.snapshot().diameters[0].series[1].x.size(), 1u);
  EXPECT_FALSE(w.banner_shown());
  EXPECT_EQ(w.findChild<QSlider*>("time_slider")->value(), 0);
}

// A mark on the shown frame and a note, in the record's event log and the window's.
void CheckMarksAndNotes(ConsoleWindow& w, const fs::path& rec) {
  w.findChild<QLineEdit*>("mark_text")->setText("first load step");
  QTest::mouseClick(w.findChild<QPushButton*>("mark"), Qt::LeftButton);
  w.findChild<QLineEdit*>("note_text")->setText("strain gauge 3 off");
  QTest::keyClick(w.findChild<QLineEdit*>("note_text"), Qt::Key_Return);
  ASSERT_TRUE(QTest::qWaitFor([&] { return w.snapshot().events.size() >= 2; }, 10000));
  auto db = Database::Open(rec / "results" / "tubescope.db");
  const auto events = EventStore(*db).Events();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, EventKind::kMark);
  EXPECT_EQ(events[0].frame, 0);
  EXPECT_EQ(events[0].message, "first load step");
  EXPECT_EQ(events[1].kind, EventKind::kNote);
  EXPECT_EQ(events[1].frame, 0);
  EXPECT_EQ(w.findChild<QTableWidget*>("events")->rowCount(), 2);
}

TEST_F(Console, ReplaysAProcessedRecordAndReadsOffEveryPanel) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyThreeFrameRecordCalibrated(rec);
  // Virtual hoop gauges every 45 degrees at 250 mm: the status bar reads them off the field.
  Rig rig = Rig::Load(rec / "rig.yaml");
  for (int a = 0; a < 360; a += 45) rig.gauges.push_back(fmt::format("G{}:250:{}:hoop:40", a, a));
  rig.Save(rec / "rig.yaml");
  const auto p = testing::RunTubescope({"process", rec.string()});
  ASSERT_EQ(p.exit_code, 0) << p.out << p.err;
  // The controller's log imported: the status bar shows the frame's cycle.
  const auto imp = testing::RunTubescope(
      {"load-history", "import", rec.string(), "--csv",
       testing::ThreeFrameRecord().string() + ".truth/controller_log.csv", "--offset", "-12.5"});
  ASSERT_EQ(imp.exit_code, 0) << imp.out << imp.err;
  EngineOptions eo;
  eo.mode = Mode::kRecord;
  eo.record_dir = rec;
  ConsoleWindow w(eo);
  w.resize(1500, 1000);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  ASSERT_TRUE(
      QTest::qWaitFor([&] { return w.go_no_go_done() && w.snapshot().view_frame == 2; }, 30000));
  EXPECT_TRUE(w.windowTitle().startsWith("TubeScope")) << w.windowTitle().toStdString();
  ASSERT_NO_FATAL_FAILURE(CheckReplayGoNoGo(w));
  ASSERT_NO_FATAL_FAILURE(CheckReplayPanels(w));
  ASSERT_NO_FATAL_FAILURE(CheckReplayViewAndSlider(w));
  ASSERT_NO_FATAL_FAILURE(CheckMarksAndNotes(w, rec));
  // The layout is kept between runs.
  w.close();
  EXPECT_TRUE(QSettings("TubeScope", "console").contains("main_split"));
}

// The live window after its 6 shots: every shot measured, the tiles, the chart, the 3D view;
// the cameras loop over the record's frames 0, 1, 2 (pair B knocked in 1 and 2), one per
// trigger, the test shot's included: the last shot shows B moved or jumped back.
void CheckLiveWindow(ConsoleWindow& w, const Snapshot& s) {
  EXPECT_EQ(s.shots, 6);
  EXPECT_EQ(s.failed, 0);
  EXPECT_EQ(s.view_frame, 5);
  for (const CameraTile& t : s.tiles) {
    EXPECT_TRUE(t.up) << t.id;
    EXPECT_EQ(t.frame, 5) << t.id;
    EXPECT_EQ(t.shots, 6) << t.id;
    const QImage im = w.findChild<QLabel*>(QString::fromStdString("tile_" + t.id))
                          ->pixmap(Qt::ReturnByValue)
                          .toImage();
    EXPECT_GT(MeanGrey(im), 20.) << t.id;
  }
  EXPECT_GT(CorrectedPixels(w), 40);
  EXPECT_GT(CountColoured(w.Grab3D()), 2000);
  EXPECT_TRUE(w.banner_shown());
  EXPECT_TRUE(w.banner_text().contains("ALARM pair B")) << w.banner_text().toStdString();
  // Shown within 100 ms of being stored (the last measured frame).
  EXPECT_GE(w.last_update_ms(), 0.);
  EXPECT_LE(w.last_update_ms(), 100.);
  std::printf("console: last frame shown %.1f ms after it was stored\n", w.last_update_ms());
}

// The drift alarms and the mark in the record's event log, and the window's table of it.
void CheckLiveEvents(ConsoleWindow& w, const fs::path& rec) {
  auto db = Database::Open(rec / "results" / "tubescope.db");
  int moved = 0, jumped = 0, marks = 0;
  for (const Event& e : EventStore(*db).Events()) {
    moved += e.kind == EventKind::kAlarm && e.message.find("pair B has moved") == 0;
    jumped += e.kind == EventKind::kAlarm && e.message.find("pair B jumped") == 0;
    if (e.kind == EventKind::kMark) {
      ++marks;
      EXPECT_EQ(e.message, "peak of cycle 1");
      EXPECT_GE(e.frame.value_or(-1), 1);
    }
  }
  EXPECT_GE(moved, 1);
  EXPECT_GE(jumped, 1);
  EXPECT_EQ(marks, 1);
  EXPECT_EQ(w.findChild<QTableWidget*>("events")->rowCount(),
            static_cast<int>(EventStore(*db).Events().size()));
}

// The window as a person sees it, through a PNG: the tiles, the chart and the 3D view.
void CheckLiveScreenshot(ConsoleWindow& w, const Snapshot& s, const fs::path& png) {
  ASSERT_TRUE(GrabWindow(w).save(QString::fromStdString(png.string())));
  const QImage shot(QString::fromStdString(png.string()));
  ASSERT_FALSE(shot.isNull());
  for (const CameraTile& t : s.tiles) {
    EXPECT_GT(MeanGrey(Region(shot, w, QString::fromStdString("tile_" + t.id))), 20.) << t.id;
  }
  const QImage chart = Region(shot, w, "chart_diameter");
  EXPECT_GT(CountColour(chart, kCorrectedRgb[0], kCorrectedRgb[1], kCorrectedRgb[2]), 40);
  EXPECT_GT(CountColoured(Region(shot, w, "view3d")), 2000);
  EXPECT_GT(CountColour(Region(shot, w, "banner"), 200, 20, 20), 500);
  if (const char* out = std::getenv("TUBESCOPE_CONSOLE_LIVE_SCREENSHOT")) shot.save(out);
}

TEST_F(Console, LiveOnFakeCamerasMeasuresEveryShotAndRaisesTheDriftAlarm) {
  const fs::path source = testing::ThreeFrameRecord();
  testing::TempDir tmp;
  const testing::ServedRecord served(source, tmp / "fake-cameras.log");
  ASSERT_TRUE(served.ready()) << served.log();

  Rig rig = Rig::Load(source / "rig.yaml");
  rig.acquisition.width = 1600;
  rig.acquisition.height = 1200;
  rig.acquisition.timeout_s = 2.;
  const fs::path rig_yaml = tmp / "rig.yaml", rec = tmp / "rec";
  rig.Save(rig_yaml);
  PrepareRecordForAcquisition(rec, rig_yaml);
  fs::create_directories(rec / "results");
  fs::copy_file(source.parent_path() / "rec.truth" / "calibration.yaml",
                rec / "results" / "calibration.yaml");

  EngineOptions eo;
  eo.mode = Mode::kLive;
  eo.record_dir = rec;
  eo.rig_yaml = rig_yaml;
  eo.factory = AravisCameraFactory();
  eo.interval_s = 1.5;
  eo.count = 6;
  ConsoleWindow w(eo);
  w.resize(1500, 1000);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));

  // The go/no-go list from a test shot through the fake cameras.
  ASSERT_TRUE(QTest::qWaitFor([&] { return w.go_no_go_done(); }, 60000));
  for (const char* item : {"cameras", "exposure", "focus", "sync skew", "disk space"}) {
    ASSERT_NE(Find(w.go_no_go(), item), nullptr) << item;
    EXPECT_EQ(Find(w.go_no_go(), item)->light, Light::kGreen)
        << item << ": " << Find(w.go_no_go(), item)->reason;
  }
  auto* start = w.findChild<QPushButton*>("start");
  ASSERT_TRUE(start->isEnabled());
  QTest::mouseClick(start, Qt::LeftButton);

  // A mark while running, once the second shot is measured.
  ASSERT_TRUE(QTest::qWaitFor([&] { return w.applied_measured() >= 2; }, 60000));
  w.findChild<QLineEdit*>("mark_text")->setText("peak of cycle 1");
  w.activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(&w));
  QTest::keyClick(&w, Qt::Key_M, Qt::ControlModifier);  // the shortcut
  const bool done = QTest::qWaitFor(
      [&] { return w.engine().state() == RunState::kStopped && w.applied_measured() == 6; }, 90000);
  const Snapshot& s = w.snapshot();
  if (!done) {  // what the window shows, to tell a lost camera from a stuck display
    std::string log;
    for (const Event& e : s.events) log += "\n  " + ToString(e.kind) + ": " + e.message;
    FAIL() << "engine " << ToString(w.engine().state()) << ", shots " << s.shots << ", measured "
           << w.applied_measured() << ", failed " << s.failed << ", events:" << log;
  }
  ASSERT_NO_FATAL_FAILURE(CheckLiveWindow(w, s));
  ASSERT_NO_FATAL_FAILURE(CheckLiveEvents(w, rec));
  ASSERT_NO_FATAL_FAILURE(CheckLiveScreenshot(w, s, tmp / "console.png"));
  w.close();
}

TEST_F(Console, FollowsARecordAnotherProcessWritesAndMeasuresEachNewShot) {
  const fs::path source = testing::ThreeFrameRecord();
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  // The record as an acquisition starts it: rig.yaml, an empty index, the calibration.
  fs::create_directories(rec / "frames");
  fs::create_directories(rec / "results");
  fs::copy_file(source / "rig.yaml", rec / "rig.yaml");
  fs::copy_file(source.parent_path() / "rec.truth" / "calibration.yaml",
                rec / "results" / "calibration.yaml");
  std::vector<std::string> index_lines;
  {
    std::istringstream in(testing::ReadFile(source / "frames" / "index.csv"));
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) index_lines.push_back(line);
    }
  }
  ASSERT_EQ(index_lines.size(), 4u);  // header + 3 frames
  auto write_index = [&](std::size_t frames) {
    std::string text;
    for (std::size_t i = 0; i <= frames; ++i) text += index_lines[i] + "\n";
    testing::WriteFile(rec / "frames" / "index.tmp", text);
    fs::rename(rec / "frames" / "index.tmp", rec / "frames" / "index.csv");
  };
  write_index(0);

  EngineOptions eo;
  eo.mode = Mode::kFollow;
  eo.record_dir = rec;
  eo.count = 3;
  ConsoleWindow w(eo);
  w.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&w));
  ASSERT_TRUE(QTest::qWaitFor([&] { return w.go_no_go_done(); }, 30000));
  EXPECT_EQ(Find(w.go_no_go(), "cameras")->light, Light::kAmber);  // not ours to discover
  EXPECT_EQ(Find(w.go_no_go(), "exposure")->reason, "no shot yet");
  auto* start = w.findChild<QPushButton*>("start");
  ASSERT_TRUE(start->isEnabled());
  QTest::mouseClick(start, Qt::LeftButton);

  // "Another process" writes a shot every second, as `acquire` does (images, then the index).
  for (std::size_t f = 0; f < 3; ++f) {
    const std::string dir = fmt::format("{:06d}", f);
    testing::CopyTree(source / "frames" / dir, rec / "frames" / dir);
    write_index(f + 1);
    QTest::qWait(1000);
  }
  ASSERT_TRUE(QTest::qWaitFor(
      [&] { return w.engine().state() == RunState::kStopped && w.applied_measured() == 3; }, 60000))
      << "measured " << w.applied_measured() << ", " << ToString(w.engine().state());
  const Snapshot& s = w.snapshot();
  EXPECT_EQ(s.shots, 3);
  EXPECT_EQ(s.view_frame, 2);
  for (const CameraTile& t : s.tiles) EXPECT_EQ(t.frame, 2) << t.id;
  EXPECT_TRUE(w.banner_text().contains("pair B has moved")) << w.banner_text().toStdString();
  EXPECT_GT(CountColoured(w.Grab3D()), 2000);
  EXPECT_LE(w.last_update_ms(), 100.);
  if (const char* out = std::getenv("TUBESCOPE_CONSOLE_FOLLOW_SCREENSHOT")) GrabWindow(w).save(out);
  w.close();
}

TEST_F(Console, StartNeedsGreenChecksOrAnOverrideWithItsReasonLogged) {
  // A record without calibration: the calibration check is red, Start stays disabled until
  // an override with a typed reason, which goes into the event log.
  const fs::path source = testing::ThreeFrameRecord();
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyTree(source, rec);
  EngineOptions eo;
  eo.mode = Mode::kFollow;
  eo.record_dir = rec;
  ConsoleWindow w(eo);
  w.show();
  ASSERT_TRUE(QTest::qWaitFor([&] { return w.go_no_go_done(); }, 30000));
  const GoNoGoItem* cal = Find(w.go_no_go(), "calibration");
  ASSERT_NE(cal, nullptr);
  EXPECT_EQ(cal->light, Light::kRed);
  EXPECT_NE(cal->reason.find("no results/calibration.yaml"), std::string::npos) << cal->reason;
  auto* start = w.findChild<QPushButton*>("start");
  EXPECT_FALSE(start->isEnabled());
  EXPECT_TRUE(w.findChild<QPushButton*>("override")->isEnabled());
  w.Override("   ");  // no reason: no override
  EXPECT_FALSE(start->isEnabled());
  w.Override("rehearsal of the camera set-up, nothing to measure");
  EXPECT_TRUE(start->isEnabled());
  auto db = Database::Open(rec / "results" / "tubescope.db");
  const auto events = EventStore(*db).Events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::kNote);
  EXPECT_EQ(events[0].message,
            "go/no-go override (red: calibration): rehearsal of the camera set-up, nothing to "
            "measure");
  w.close();
}

}  // namespace
}  // namespace tubescope::console
