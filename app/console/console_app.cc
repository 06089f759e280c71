#include "app/console/console_app.h"

#include <QApplication>
#include <QPainter>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>

#include <chrono>
#include <cstdio>

#include "core/util/error.h"

namespace tubescope::console {

void PrepareQtForVtk() { QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat()); }

QImage GrabWindow(ConsoleWindow& window) {
  QImage image = window.grab().toImage();
  auto* view = window.findChild<QWidget*>("view3d");
  if (view && view->isVisible()) {
    QPainter p(&image);
    const QPoint at = view->mapTo(&window, QPoint(0, 0));
    p.drawImage(QRect(at, view->size()), window.Grab3D());
  }
  return image;
}

ConsoleSummary RunConsoleApp(const ConsoleAppOptions& o) {
  if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") &&
      qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) {
    throw Error("tubescope console needs a display (DISPLAY is not set; under no screen use "
                "xvfb-run -a tubescope console ...)");
  }
  PrepareQtForVtk();
  int argc = 1;
  char name[] = "tubescope";
  char* argv[] = {name, nullptr};
  QApplication app(argc, argv);
  QApplication::setOrganizationName("TubeScope");
  QApplication::setApplicationName("console");
  ConsoleWindow window(o.engine, o.window);
  window.show();
  int status = 0;
  auto* timer = new QTimer(&window);
  bool started = false;
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(o.screenshot_timeout_s));
  QObject::connect(timer, &QTimer::timeout, &window, [&] {
    if (o.autostart && !started && window.go_no_go_done()) {
      started = true;
      if (StartAllowed(window.go_no_go())) {
        window.engine().Start();
      } else {
        std::fprintf(stderr, "tubescope: error: not started: a go/no-go check is red\n");
        status = 1;
        window.close();
        return;
      }
    }
    if (o.screenshot.empty()) return;
    const bool ready = o.autostart ? started && window.engine().state() == RunState::kStopped &&
                                         window.applied_measured() >= window.snapshot().shots
                                   : window.go_no_go_done() && window.snapshot().view_frame >= 0;
    if (!ready && (o.autostart || std::chrono::steady_clock::now() < until)) return;
    if (!GrabWindow(window).save(QString::fromStdString(o.screenshot.string()))) status = 1;
    if (!ready) status = 1;
    window.close();
  });
  timer->start(250);
  const int rc = app.exec();
  ConsoleSummary run;
  run.exit_code = status != 0 ? status : rc;
  run.engine = window.engine().stats();
  run.update_ms = window.update_ms();
  return run;
}

}  // namespace tubescope::console
