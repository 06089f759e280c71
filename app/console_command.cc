// `tubescope console`: the operator console window (app/console/).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "acquisition/live/shot_recorder.h"
#include "app/commands.h"
#include "app/live_summary.h"
#include "app/console/console_app.h"

namespace tubescope::app {

void RegisterConsole(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "console",
      "The operator console: one window to prepare, run and watch a test (go/no-go checks, "
      "camera tiles, 3D view, diameter and drift charts, event log, Start/Pause/Stop/Mark; "
      "docs/console.md)");
  cmd->footer(
      "Modes: --rig R --out REC (live cameras), --follow REC (another process acquires; "
      "new shots are measured here), --record REC (a finished record, with a time slider). "
      "Keys: F5 Start, F6 Pause, F8 Stop, Ctrl+M Mark, Ctrl+L note, Ctrl+U unwrapped map. "
      "Needs a display (under none: xvfb-run -a tubescope console ...).");
  struct Args {
    std::string rig, out, follow, record, screenshot, controller_log;
    double interval = 0., log_offset = 0.;
    int count = 0, planned = 1000;
    bool autostart = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--rig", a->rig, "rig.yaml (live mode, with --out)")->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Record folder to acquire into (live mode)");
  cmd->add_option("--follow", a->follow, "Record another process is acquiring into")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--record", a->record, "A finished record to replay")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--interval", a->interval, "Seconds between shots (live; default rig.yaml)");
  cmd->add_option("--count", a->count, "Stop by itself after this many shots (0 = until Stop)");
  cmd->add_option("--controller-log", a->controller_log,
                  "The loading frame's log as the controller writes it (live / follow): stored "
                  "as the record's loading history as it grows, the shown frame's cycle in the "
                  "status bar (docs/load-history.md)");
  cmd->add_option("--log-offset", a->log_offset,
                  "Seconds added to the controller's clock to get the cameras'")
      ->capture_default_str();
  cmd->add_option("--planned", a->planned, "Planned shots, for the disk-space check")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--screenshot", a->screenshot,
                  "Save the window to this PNG once checked and showing a measured frame (with "
                  "--autostart: once stopped), then quit");
  cmd->add_flag("--autostart", a->autostart,
                "Start as soon as no go/no-go check is red (unattended rehearsals; with "
                "--count and --screenshot: the picture after the last shot is measured)");
  cmd->callback([&action, a] {
    const int modes = !a->out.empty() + !a->follow.empty() + !a->record.empty();
    if (modes != 1 || (!a->out.empty() && a->rig.empty()) || (a->out.empty() && !a->rig.empty())) {
      throw CLI::ValidationError("console",
                                 "give one of --rig R --out REC, --follow REC or --record REC");
    }
    action = [a] {
      console::ConsoleAppOptions o;
      o.engine.mode = !a->out.empty()      ? console::Mode::kLive
                      : !a->follow.empty() ? console::Mode::kFollow
                                           : console::Mode::kRecord;
      o.engine.record_dir = !a->out.empty() ? a->out : !a->follow.empty() ? a->follow : a->record;
      o.engine.rig_yaml = a->rig;
      if (o.engine.mode == console::Mode::kLive) o.engine.factory = AravisCameraFactory();
      o.engine.interval_s = a->interval;
      o.engine.count = a->count;
      o.engine.controller_log = a->controller_log;
      o.engine.log_offset_s = a->log_offset;
      o.window.planned_shots = a->planned;
      o.screenshot = a->screenshot;
      o.autostart = a->autostart;
      const console::ConsoleSummary run = console::RunConsoleApp(o);
      // What monitor prints, for rehearsals and soaks.
      for (const RecorderSummary& r : run.engine.recorder) PrintRecorderSummary(r);
      const auto& c = run.engine.counts;
      if (c.processed + c.failed > 0) {
        std::printf("%d shots measured (%d back-filled), %d failed, %zu left pending\n",
                    c.processed, c.backfilled, c.failed, run.engine.left);
        PrintLatencies("latency shot -> measurements", run.engine.latency_s, "s");
        PrintLatencies("window behind the store", run.update_ms, "ms");
      }
      return run.exit_code;
    };
  });
}

}  // namespace tubescope::app
