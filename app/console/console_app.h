// `tubescope console`: the Qt application around the console window.
#pragma once

#include <filesystem>
#include <string>

#include "app/console/console_window.h"

namespace tubescope::console {

struct ConsoleAppOptions {
  EngineOptions engine;
  WindowOptions window;
  // Write the window (with its 3D view) to this PNG once the go/no-go list and a measured
  // frame are shown, then quit (documentation screenshots, checks without a person).
  // With `autostart`: after the engine has stopped (give the engine a count).
  std::filesystem::path screenshot;
  double screenshot_timeout_s = 60.;
  // Press Start as soon as the go/no-go list allows it (unattended rehearsals and soaks);
  // never over a red check.
  bool autostart = false;
};

struct ConsoleSummary {
  int exit_code = 0;
  EngineStats engine;
  std::vector<double> update_ms;  // store -> window, per measured frame
};
// Sets up OpenGL for VTK, creates the QApplication and runs the window until it is closed.
ConsoleSummary RunConsoleApp(const ConsoleAppOptions& options);
// The default surface format VTK's widget needs; call before constructing a QApplication.
void PrepareQtForVtk();
// The whole window as a person sees it: the widgets with the 3D view's framebuffer painted in.
QImage GrabWindow(ConsoleWindow& window);

}  // namespace tubescope::console
