// Live acquisition commands: cameras, acquire, acquire-calibration, monitor.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <set>
#include <thread>

#include <fmt/core.h>

#include "acquisition/live/calibration_capture.h"
#include "acquisition/live/camera_source.h"
#include "acquisition/live/shot_recorder.h"
#include "analysis/processing/live_processing.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/result_store.h"
#include "app/commands.h"
#include "app/live_summary.h"
#include "app/mode_option.h"
#include "app/stop_signal.h"
#include "core/database/run_store.h"
#include "core/record/rig.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/version.h"

namespace tubescope::app {
namespace {

std::string Health(const ShotResult& r) {
  std::string s;
  for (const CameraHealth& c : r.cameras) {
    s += fmt::format(" {}:{}", c.id, c.up ? "ok" : "DOWN");
    if (c.stats.failures > 0) s += fmt::format("({} failed)", c.stats.failures);
  }
  return s;
}

void PrintShot(const ShotResult& r, int count) {
  std::printf("shot %d%s t=%.1fs (+%.0f ms) %d/%d cameras skew %.1f ms%s%s |%s\n", r.frame,
              count > 0 ? fmt::format(" ({} to go)", count).c_str() : "", r.timestamp_s,
              r.start_delay_ms, r.cameras_ok, r.cameras_expected, r.skew_ms,
              r.skew_exceeded ? " SKEW" : "", r.missing.empty() ? "" : " INCOMPLETE",
              Health(r).c_str());
  std::fflush(stdout);
}

// One line per measured shot: latency, corrected diameters, every pair's stagger, each with
// its sigma where the frame has one.
void PrintMeasured(const LiveResult& r) {
  const FrameProcessResult& a = r.processed;
  std::string line = fmt::format("  frame {}{}: {:.2f} s after the shot", a.frame,
                                 r.backfilled ? " (back-filled)" : "", r.latency_s);
  if (!a.ok) {
    line += "  FAILED: " + a.message;
  } else {
    for (const Measurement& m : a.result.measurements) {
      if (m.method == Method::kCorrected && m.estimator == Estimator::kMesh) {
        line += fmt::format("  D({:g}) = {:.2f}{} mm{}", m.height_mm, m.diameter_mm,
                            m.sigma ? fmt::format(" ± {:.2f}", m.sigma->Total()) : "",
                            m.flag.empty() ? "" : " WEAK (" + m.flag + ")");
      }
    }
    const auto pm = [](std::optional<double> sigma) {
      return sigma ? fmt::format(" ± {:.2f}", *sigma) : std::string();
    };
    for (const Stagger& st : a.result.stagger) {
      line += fmt::format("  stagger {}: {:+.2f}{}, {:+.2f}{} mm", st.pair, st.px_mm,
                          pm(st.sigma_px_mm), st.pz_mm, pm(st.sigma_pz_mm));
    }
  }
  if (r.load) {
    line += fmt::format("  cycle {}{} {:+.2f} mm", r.load->cycle,
                        r.load->half.empty() ? "" : " " + r.load->half, r.load->displacement_mm);
  }
  if (r.field) {
    line += fmt::format("  fields {}/{} followed", r.field->followed, r.field->points);
    if (r.field->reference_updates > 0) {
      line += fmt::format(" ({} reference updates)", r.field->reference_updates);
    }
    if (r.field->peak_e_hoop) {
      line += fmt::format(", peak hoop {:.0f} microstrain at {:.0f} mm, {:.0f} deg",
                          1e6 * *r.field->peak_e_hoop, r.field->peak_height_mm.value_or(0.),
                          r.field->peak_angle_deg.value_or(0.));
    }
  } else if (!r.field_problem.empty()) {
    line += "  no field: " + r.field_problem;
  }
  for (const auto& [name, g] : r.gauges) {
    line += g.strain ? fmt::format("  {} {:.0f} ± {:.0f} µε", name, 1e6 * *g.strain, 1e6 * g.sigma)
                     : fmt::format("  {} no value", name);
  }
  for (const auto& [name, e] : r.extensometers) {
    line += e.change_mm ? fmt::format("  {} {:+.3f} ± {:.3f} mm", name, *e.change_mm, e.sigma_mm)
                        : fmt::format("  {} no value", name);
  }
  if (r.bulge && r.bulge->ok) {
    line += fmt::format("  bulge {:.2f} mm at {:.0f} mm{}", r.bulge->amplitude_mm,
                        r.bulge->height_mm, r.bulge_beyond ? " (beyond the noise band)" : "");
  }
  if (r.waiting > 0) line += fmt::format("  [{} waiting]", r.waiting);
  if (!r.log_problem.empty()) line += "\n  controller log: " + r.log_problem;
  if (!r.bulge_onset.empty()) line += "\n  EVENT " + r.bulge_onset;
  for (const DriftAlarm& alarm : r.alarms) {
    line += fmt::format("\n  {} {}", alarm.raised ? "ALARM" : "cleared", alarm.message);
  }
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

// --follow: another process acquires; every new indexed frame not yet done is submitted.
void FollowRecord(const TestRecord& record, RunStore& runs, LiveProcessor& processor, int count) {
  std::set<int> seen;
  for (const FrameRow& f : runs.Frames()) {
    if (f.status == FrameStatus::kDone) seen.insert(f.frame);
  }
  // --count N: until N of the record's frames are seen (done before, or submitted now).
  while (!g_stop && (count == 0 || static_cast<int>(seen.size()) < count)) {
    for (const FrameEntry& e : record.Frames()) {
      if (seen.insert(e.frame).second) processor.Submit(e.frame);
    }
    if (count > 0 && static_cast<int>(seen.size()) >= count) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

struct AcquireArgs {
  std::string rig, out;
  double interval = 0.;
  int count = 0;
};

void AddAcquireOptions(CLI::App* cmd, AcquireArgs& a) {
  cmd->add_option("--rig", a.rig, "rig.yaml (cameras by serial, acquisition settings)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a.out, "Record folder (created, or continued when it has the same rig)")
      ->required();
  cmd->add_option("--interval", a.interval,
                  "Seconds between shots (default rig.yaml acquisition.interval_s)");
  cmd->add_option("--count", a.count, "Number of shots (default 0 = until Ctrl-C)");
}

// `cameras`: the GigE Vision cameras found, each with the rig camera it is; exit 3 when a rig
// camera is missing.
int RunCameras(const std::string& rig_yaml) {
  std::optional<Rig> r;
  if (!rig_yaml.empty()) r = Rig::Load(rig_yaml);
  const auto cams = ListCameras();
  std::printf("%-28s %-16s %-20s %-14s %-16s %s\n", "id", "vendor", "model", "serial", "address",
              "rig camera");
  for (const CameraInfo& c : cams) {
    std::string which = "-";
    if (r) {
      for (const Camera& rc : r->cameras) {
        if (rc.serial == c.serial) which = rc.id;
      }
    }
    std::printf("%-28s %-16s %-20s %-14s %-16s %s\n", c.device_id.c_str(), c.vendor.c_str(),
                c.model.c_str(), c.serial.c_str(), c.address.c_str(), which.c_str());
  }
  int missing = 0;
  if (r) {
    for (const Camera& rc : r->cameras) {
      bool found = false;
      for (const CameraInfo& c : cams) found |= c.serial == rc.serial;
      if (!found) {
        std::printf("rig camera %s (serial %s): NOT FOUND\n", rc.id.c_str(), rc.serial.c_str());
        ++missing;
      }
    }
  }
  std::printf(
      "%zu camera(s) found%s\n", cams.size(),
      r ? fmt::format(", {} of the rig's {} missing", missing, r->cameras.size()).c_str() : "");
  return missing > 0 ? 3 : 0;
}

void RegisterCameras(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "cameras",
      "List the GigE Vision cameras on the network (id, model, serial, address) and, with "
      "--rig, which rig camera each one is and which rig cameras are missing");
  auto rig = std::make_shared<std::string>();
  cmd->add_option("--rig", *rig, "rig.yaml to map serial numbers to camera ids")
      ->check(CLI::ExistingFile);
  cmd->callback([&action, rig] { action = [rig] { return RunCameras(*rig); }; });
}

// `acquire`: exit 3 when a shot was incomplete.
int RunAcquire(const AcquireArgs& a) {
  PrepareRecordForAcquisition(a.out, a.rig);
  StopOnSignal stop;
  RecorderOptions o;
  o.interval_s = a.interval;
  o.count = a.count;
  int done = 0;
  const RecorderSummary s = RecordShots(
      a.out, AravisCameraFactory(), o,
      [&](const ShotResult& r) {
        ++done;
        PrintShot(r, a.count > 0 ? a.count - done : 0);
      },
      StopFlag(g_stop));
  PrintRecorderSummary(s);
  return s.incomplete > 0 ? 3 : 0;
}

void RegisterAcquireShots(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "acquire",
      "Capture synchronized shots from the rig's cameras into a test record: every interval "
      "all cameras are triggered, each shot is written as frames/NNNNNN/<cam>.png plus a row "
      "in frames/index.csv (docs/acquisition.md)");
  cmd->footer(
      "Ctrl-C stops after the current shot. A camera that stops answering is reconnected "
      "in the background while the others go on; its shots are kept and marked incomplete.");
  auto a = std::make_shared<AcquireArgs>();
  AddAcquireOptions(cmd, *a);
  cmd->callback([&action, a] { action = [a] { return RunAcquire(*a); }; });
}

struct CalibrationCaptureArgs {
  std::string rig, out, pair;
  int count = 0;
  double interval = 0.;
};

void PrintCapture(const CaptureResult& r) {
  std::string cov;
  for (const auto& [cam, share] : r.coverage) cov += fmt::format(" {} {:.0f}%", cam, 100. * share);
  std::printf("capture %d: %s; %d views, coverage%s; %s\n", r.capture,
              r.ok ? "kept" : ("not kept: " + r.message).c_str(), r.views, cov.c_str(),
              r.advice.c_str());
  std::fflush(stdout);
}

// `acquire-calibration`: captures on Enter (or every --interval) until q, Ctrl-C or --count.
int RunAcquireCalibration(const CalibrationCaptureArgs& a) {
  PrepareRecordForAcquisition(a.out, a.rig);
  StopOnSignal stop;
  CalibrationCaptureOptions o;
  o.pair = a.pair;
  o.count = a.count;
  o.interval_s = a.interval;
  const auto wait_for_user = [] {
    std::printf("Enter: capture, q: finish > ");
    std::fflush(stdout);
    std::string line;
    if (!std::getline(std::cin, line)) return false;
    return line != "q";
  };
  const auto s = CaptureCalibrationViews(a.out, AravisCameraFactory(), o, PrintCapture,
                                         wait_for_user, StopFlag(g_stop));
  std::printf("%d captures, %d kept, %d views of %s%s\n", s.captures, s.kept, s.views,
              a.pair.c_str(), s.enough ? " (enough)" : " (not enough yet)");
  return 0;
}

void RegisterAcquireCalibration(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "acquire-calibration",
      "Capture calibration views live: each capture triggers the pair's cameras (or all, "
      "for the world board), keeps the view when every camera sees the whole board, and "
      "prints the coverage of each camera's image so far (docs/acquisition.md)");
  cmd->footer(
      "Without --interval: press Enter to capture, type q and Enter to finish. The record "
      "is created from --rig if it does not exist.");
  auto a = std::make_shared<CalibrationCaptureArgs>();
  cmd->add_option("--rig", a->rig, "rig.yaml")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Record folder")->required();
  cmd->add_option("--pair", a->pair, "Stereo pair id (e.g. A), or world")->required();
  cmd->add_option("--count", a->count, "Captures to make (0 = until q / Ctrl-C)");
  cmd->add_option("--interval", a->interval, "Capture every S seconds instead of on Enter");
  cmd->callback([&action, a] { action = [a] { return RunAcquireCalibration(*a); }; });
}

struct MonitorArgs {
  AcquireArgs acquire;
  std::string follow;
  Matcher matcher = StereoOptions{}.matcher;
  bool no_fields = false;
  std::string controller_log;
  double log_offset_s = 0.;
};

// The shots still waiting measured (unless stopped), the run finished and the tally printed;
// exit 1 when the store failed, else `status`.
int FinishMonitor(LiveProcessor& processor, RunStore& runs, std::int64_t run, int status) {
  if (!g_stop) std::printf("processing the shots still waiting ...\n");
  const std::set<int> left = processor.Finish(g_stop);
  runs.FinishRun(run, g_stop ? RunStatus::kInterrupted : RunStatus::kFinished);
  const auto c = processor.counts();
  std::printf("%d shots measured (%d back-filled), %d failed, %zu left pending%s\n", c.processed,
              c.backfilled, c.failed, left.size(),
              left.empty() ? "" : " (`tubescope process` completes them)");
  if (!processor.fatal_error().empty()) {
    std::fprintf(stderr, "tubescope: error: %s\n", processor.fatal_error().c_str());
    return 1;
  }
  return status;
}

// `monitor`: acquires (or follows another acquisition) and measures every shot on a processing
// thread behind a bounded queue: a slow frame delays its measurement, never the next shot
// (docs/acquisition.md).
int RunMonitor(const MonitorArgs& m) {
  const AcquireArgs& a = m.acquire;
  const std::string dir = m.follow.empty() ? a.out : m.follow;
  if (m.follow.empty()) PrepareRecordForAcquisition(a.out, a.rig);
  StopOnSignal stop;
  const TestRecord record = TestRecord::Open(dir);
  auto db = Database::Open(record.database_path());
  RunStore runs(*db);
  LiveProcessingOptions lo;
  lo.process.pipeline.stereo.matcher = m.matcher;
  lo.process.fields.enabled = !m.no_fields;
  lo.controller_log = m.controller_log;
  lo.log_offset_s = m.log_offset_s;
  const auto run = runs.BeginRun({"monitor", SoftwareVersion(), OptionsJson(lo.process)});
  LiveProcessor processor(record, run, lo, PrintMeasured);
  int status = 0;
  if (!m.follow.empty()) {
    FollowRecord(record, runs, processor, a.count);
  } else {
    RecorderOptions o;
    o.interval_s = a.interval;
    o.count = a.count;
    const RecorderSummary s = RecordShots(
        a.out, AravisCameraFactory(), o,
        [&](const ShotResult& r) {
          PrintShot(r, 0);
          if (r.cameras_ok > 0) processor.Submit(r.frame, r.triggered_at);
        },
        StopFlag(g_stop));
    PrintRecorderSummary(s);
    status = s.incomplete > 0 ? 3 : 0;
  }
  return FinishMonitor(processor, runs, run, status);
}

void RegisterMonitor(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "monitor",
      "Acquire (as `acquire`) and measure every shot on a processing thread of its own, "
      "printing each shot's latency, diameters and stagger; with --follow, measure the "
      "shots another `acquire` is writing instead");
  cmd->footer(
      "Needs results/calibration.yaml in the record (tubescope calibrate). Shots keep their "
      "schedule while processing runs; when it falls behind, the newest shot is measured "
      "first and the others are back-filled before monitor exits. Ctrl-C: the frame being "
      "measured is finished, the rest stay pending for `tubescope process`.");
  auto m = std::make_shared<MonitorArgs>();
  AcquireArgs& a = m->acquire;
  cmd->add_option("--rig", a.rig, "rig.yaml (not with --follow)")->check(CLI::ExistingFile);
  cmd->add_option("--out", a.out, "Record folder");
  cmd->add_option("--interval", a.interval, "Seconds between shots");
  cmd->add_option("--count", a.count, "Number of shots (0 = until Ctrl-C)");
  cmd->add_option("--follow", m->follow, "Record another process is acquiring into");
  AddModeOption(*cmd, "--matcher", m->matcher,
                "dic (the default: image correlation on a 2 mm grid) or sgbm (semi-global "
                "matching alone, denser and less accurate), as in `process`");
  cmd->add_flag("--no-fields", m->no_fields,
                "Do not follow material points: no displacement or strain per shot (made by "
                "default from the first measured shot, ~0.3 s a shot; docs/tracking.md)");
  cmd->add_option("--controller-log", m->controller_log,
                  "The loading frame's log as the controller writes it during the test: read "
                  "again when it grows, stored as the record's loading history, each frame's "
                  "cycle shown (columns found by name; docs/load-history.md)");
  cmd->add_option("--log-offset", m->log_offset_s,
                  "Seconds added to the controller's clock to get the cameras' (as "
                  "load-history import --offset)")
      ->capture_default_str();
  cmd->callback([&action, m] {
    if (m->follow.empty() && (m->acquire.rig.empty() || m->acquire.out.empty())) {
      throw CLI::ValidationError("monitor", "give --rig and --out, or --follow RECORD");
    }
    action = [m] { return RunMonitor(*m); };
  });
}

}  // namespace

void RegisterAcquire(CLI::App& app, Action& action) {
  RegisterCameras(app, action);
  RegisterAcquireShots(app, action);
  RegisterAcquireCalibration(app, action);
  RegisterMonitor(app, action);
}

}  // namespace tubescope::app
