// Live acquisition commands (issue 6): cameras, acquire, acquire-calibration, monitor.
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
#include "analysis/record_processing.h"
#include "analysis/result_store.h"
#include "app/commands.h"
#include "app/stop_signal.h"
#include "core/error.h"
#include "core/log.h"
#include "core/rig.h"
#include "core/run_store.h"
#include "core/test_record.h"
#include "core/version.h"

namespace tubescope::app {
namespace {

std::string Health(const ShotReport& r) {
  std::string s;
  for (const CameraHealth& c : r.cameras) {
    s += fmt::format(" {}:{}", c.id, c.up ? "ok" : "DOWN");
    if (c.stats.failures > 0) s += fmt::format("({} failed)", c.stats.failures);
  }
  return s;
}

void PrintShot(const ShotReport& r, int count) {
  std::printf("shot %d%s t=%.1fs %d/%d cameras skew %.1f ms%s%s |%s\n", r.frame,
              count > 0 ? fmt::format(" ({} to go)", count).c_str() : "", r.timestamp_s,
              r.cameras_ok, r.cameras_expected, r.skew_ms, r.skew_exceeded ? " SKEW" : "",
              r.missing.empty() ? "" : " INCOMPLETE", Health(r).c_str());
  std::fflush(stdout);
}

void PrintSummary(const RecorderSummary& s) {
  std::printf(
      "%d shots (%d complete, %d incomplete, %d late, %d over the skew tolerance) in %.1f s; "
      "CPU %.1f s (%.0f %% of one core)\n",
      s.shots, s.complete, s.incomplete, s.late, s.skew_exceeded, s.seconds, s.cpu_seconds,
      s.seconds > 0 ? 100. * s.cpu_seconds / s.seconds : 0.);
  std::printf("%-6s %-12s %6s %6s %6s %6s %8s %8s %9s %8s\n", "camera", "serial", "shots", "failed",
              "incomp", "reconn", "resent", "missing", "MB/s", "skew ms");
  for (const CameraStatsRow& c : s.cameras) {
    std::printf("%-6s %-12s %6lld %6lld %6lld %6lld %8lld %8lld %9.2f %8.1f\n", c.camera.c_str(),
                c.serial.c_str(), static_cast<long long>(c.shots_ok),
                static_cast<long long>(c.failures), static_cast<long long>(c.incomplete_buffers),
                static_cast<long long>(c.reconnects), static_cast<long long>(c.resent_packets),
                static_cast<long long>(c.missing_packets), c.bandwidth_mb_s(), c.max_skew_ms);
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

}  // namespace

void RegisterAcquire(CLI::App& app, Action& action) {
  {
    auto* cmd = app.add_subcommand(
        "cameras",
        "List the GigE Vision cameras on the network (id, model, serial, address) and, with "
        "--rig, which rig camera each one is and which rig cameras are missing");
    auto rig = std::make_shared<std::string>();
    cmd->add_option("--rig", *rig, "rig.yaml to map serial numbers to camera ids")
        ->check(CLI::ExistingFile);
    cmd->callback([&action, rig] {
      action = [rig] {
        std::optional<Rig> r;
        if (!rig->empty()) r = Rig::Load(*rig);
        const auto cams = ListCameras();
        std::printf("%-28s %-16s %-20s %-14s %-16s %s\n", "id", "vendor", "model", "serial",
                    "address", "rig camera");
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
              std::printf("rig camera %s (serial %s): NOT FOUND\n", rc.id.c_str(),
                          rc.serial.c_str());
              ++missing;
            }
          }
        }
        std::printf(
            "%zu camera(s) found%s\n", cams.size(),
            r ? fmt::format(", {} of the rig's {} missing", missing, r->cameras.size()).c_str()
              : "");
        return missing > 0 ? 3 : 0;
      };
    });
  }
  {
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
    cmd->callback([&action, a] {
      action = [a] {
        PrepareRecordForAcquisition(a->out, a->rig);
        StopOnSignal stop;
        RecorderOptions o;
        o.interval_s = a->interval;
        o.count = a->count;
        o.stop = &g_stop;
        const int count = a->count;
        int done = 0;
        const RecorderSummary s =
            RecordShots(a->out, AravisCameraFactory(), o, [&](const ShotReport& r) {
              ++done;
              PrintShot(r, count > 0 ? count - done : 0);
            });
        PrintSummary(s);
        return s.incomplete > 0 ? 3 : 0;
      };
    });
  }
  {
    auto* cmd = app.add_subcommand(
        "acquire-calibration",
        "Capture calibration views live: each capture triggers the pair's cameras (or all, "
        "for the world board), keeps the view when every camera sees the whole board, and "
        "prints the coverage of each camera's image so far (docs/acquisition.md)");
    cmd->footer(
        "Without --interval: press Enter to capture, type q and Enter to finish. The record "
        "is created from --rig if it does not exist.");
    struct Args {
      std::string rig, out, pair;
      int count = 0;
      double interval = 0.;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("--rig", a->rig, "rig.yaml")->required()->check(CLI::ExistingFile);
    cmd->add_option("--out", a->out, "Record folder")->required();
    cmd->add_option("--pair", a->pair, "Stereo pair id (e.g. A), or world")->required();
    cmd->add_option("--count", a->count, "Captures to make (0 = until q / Ctrl-C)");
    cmd->add_option("--interval", a->interval, "Capture every S seconds instead of on Enter");
    cmd->callback([&action, a] {
      action = [a] {
        PrepareRecordForAcquisition(a->out, a->rig);
        StopOnSignal stop;
        CalibrationCaptureOptions o;
        o.pair = a->pair;
        o.count = a->count;
        o.interval_s = a->interval;
        o.stop = &g_stop;
        o.wait_for_user = [] {
          std::printf("Enter: capture, q: finish > ");
          std::fflush(stdout);
          std::string line;
          if (!std::getline(std::cin, line)) return false;
          return line != "q";
        };
        const auto s =
            CaptureCalibrationViews(a->out, AravisCameraFactory(), o, [](const CaptureReport& r) {
              std::string cov;
              for (const auto& [cam, share] : r.coverage) {
                cov += fmt::format(" {} {:.0f}%", cam, 100. * share);
              }
              std::printf("capture %d: %s; %d views, coverage%s; %s\n", r.capture,
                          r.kept ? "kept" : ("not kept: " + r.reason).c_str(), r.views, cov.c_str(),
                          r.advice.c_str());
              std::fflush(stdout);
            });
        std::printf("%d captures, %d kept, %d views of %s%s\n", s.captures, s.kept, s.views,
                    a->pair.c_str(), s.enough ? " (enough)" : " (not enough yet)");
        return 0;
      };
    });
  }
  {
    auto* cmd = app.add_subcommand(
        "monitor",
        "Acquire (as `acquire`) and process every shot as it lands, printing the latest "
        "diameters; with --follow, process the shots another `acquire` is writing instead");
    cmd->footer("Needs results/calibration.yaml in the record (tubescope calibrate).");
    auto a = std::make_shared<AcquireArgs>();
    auto follow = std::make_shared<std::string>();
    cmd->add_option("--rig", a->rig, "rig.yaml (not with --follow)")->check(CLI::ExistingFile);
    cmd->add_option("--out", a->out, "Record folder");
    cmd->add_option("--interval", a->interval, "Seconds between shots");
    cmd->add_option("--count", a->count, "Number of shots (0 = until Ctrl-C)");
    cmd->add_option("--follow", *follow, "Record another process is acquiring into");
    cmd->callback([&action, a, follow] {
      if (follow->empty() && (a->rig.empty() || a->out.empty())) {
        throw CLI::ValidationError("monitor", "give --rig and --out, or --follow RECORD");
      }
      action = [a, follow] {
        const std::string dir = follow->empty() ? a->out : *follow;
        if (follow->empty()) PrepareRecordForAcquisition(a->out, a->rig);
        StopOnSignal stop;
        // Each shot is processed as it lands, inside the recorder's shot callback (so a slow
        // frame delays the next shot; issue 16 moves processing to its own thread).
        auto process = [dir](int frame) {
          const TestRecord record = TestRecord::Open(dir);
          auto db = Database::Open(record.database_path());
          RunStore runs(*db);
          ProcessOptions po;
          po.first_frame = frame;
          po.last_frame = frame;
          po.jobs = 1;
          const auto run = runs.BeginRun({"monitor", SoftwareVersion(), OptionsJson(po)});
          const ProcessSummary ps = ProcessRecord(record, *db, run, po);
          runs.FinishRun(run, RunStatus::kFinished);
          if (!ps.failures.empty()) {
            std::printf("  frame %d: FAILED: %s\n", frame, ps.failures.front().second.c_str());
            return;
          }
          std::string line = fmt::format("  frame {}:", frame);
          for (const Measurement& m : ResultStore(*db).Measurements(frame)) {
            if (m.method == Method::kCorrected && m.estimator == Estimator::kMesh) {
              line += fmt::format("  D({:g}) = {:.2f} mm", m.height_mm, m.diameter_mm);
            }
          }
          std::printf("%s\n", line.c_str());
          std::fflush(stdout);
        };
        if (!follow->empty()) {
          // Follow mode: poll the index for frames not yet done.
          std::set<int> seen;
          while (!g_stop) {
            const TestRecord record = TestRecord::Open(dir);
            for (const FrameEntry& e : record.Frames()) {
              if (seen.insert(e.frame).second) process(e.frame);
              if (g_stop) break;
            }
            if (a->count > 0 && static_cast<int>(seen.size()) >= a->count) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
          }
          return 0;
        }
        RecorderOptions o;
        o.interval_s = a->interval;
        o.count = a->count;
        o.stop = &g_stop;
        const RecorderSummary s =
            RecordShots(a->out, AravisCameraFactory(), o, [&](const ShotReport& r) {
              PrintShot(r, 0);
              try {
                process(r.frame);
              } catch (const std::exception& e) {
                std::printf("  frame %d: not processed: %s\n", r.frame, e.what());
              }
            });
        PrintSummary(s);
        return s.incomplete > 0 ? 3 : 0;
      };
    });
  }
}

}  // namespace tubescope::app
