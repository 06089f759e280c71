#include <CLI/CLI.hpp>

#include <cstdio>

#include <fmt/core.h>
#include "app/commands.h"
#include "app/progress_bar.h"
#include "calibration/record_calibration.h"
#include "core/database/run_store.h"
#include "core/util/options_json.h"

#include "core/util/version.h"

namespace tubescope::app {

std::string SummaryText(const CalibrationSummary& run) {
  std::string s;
  s += fmt::format("{:<8} {:>5} {:>8} {:>8} {:>12} {:>13}  {}\n", "camera", "views", "RMS px",
                   "coverage", "world PnP px", "PnP-stereo mm", "verdict");
  for (const CameraQuality& q : run.cameras) {
    s += fmt::format("{:<8} {:>5} {:>8.3f} {:>7.0f}% {:>12.3f} {:>13.2f}  {}\n", q.id, q.views_used,
                     q.rms_px, 100. * q.coverage, q.world_pnp_rms_px, q.world_pnp_vs_stereo_mm,
                     ToString(q.verdict));
  }
  s += fmt::format("\n{:<8} {:>5} {:>8} {:>11} {:>13} {:>15}  {}\n", "pair", "views", "RMS px",
                   "baseline mm", "epipolar px", "world res. mm", "verdict");
  for (const PairQuality& q : run.pairs) {
    s += fmt::format("{:<8} {:>5} {:>8.3f} {:>11.2f} {:>13.3f} {:>15.3f}  {}\n", q.id, q.views_used,
                     q.rms_px, q.baseline_mm, q.epipolar_rms_px, q.world_residual_rms_mm,
                     ToString(q.verdict));
  }
  for (const auto& w : run.warnings) s += "warning: " + w + "\n";
  s += fmt::format("\nVERDICT: {}  ({:.1f} s)\n", ToString(run.verdict), run.seconds);
  // Why not good: each camera's and pair's criteria missed.
  for (const CameraQuality& q : run.cameras) {
    for (const auto& n : q.notes) s += fmt::format("  why: camera {}: {}\n", q.id, n);
  }
  for (const PairQuality& q : run.pairs) {
    for (const auto& n : q.notes) s += fmt::format("  why: pair {}: {}\n", q.id, n);
  }
  return s;
}

int RunCalibrate(const std::string& record_dir, const std::string& results_dir, int* verdict) {
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  record.PrepareResults();
  const CalibrateOptions options;
  options.Check();
  auto db = Database::Open(record.database_path());
  RunStore runs(*db);
  const auto run_id = runs.BeginRun({"calibrate", SoftwareVersion(), options::ToJson(options)});
  try {
    const CalibrationSummary run = CalibrateRecord(record, options, MakeProgressBar());
    WriteCalibration(record, run, options, *db, run_id);
    runs.FinishRun(run_id, RunStatus::kFinished);
    std::fputs(SummaryText(run).c_str(), stdout);
    if (verdict) *verdict = static_cast<int>(run.verdict);
    std::printf("wrote %s and %s\n", record.calibration_yaml_path().c_str(),
                (record.results_dir() / "calibration" / "report.html").c_str());
  } catch (...) {
    runs.FinishRun(run_id, RunStatus::kFailed);
    throw;
  }
  return 0;
}

void RegisterCalibrate(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("calibrate",
                         "Calibrate every camera, every stereo pair and the world frame from the "
                         "record's calibration/ images; writes results/calibration.yaml and "
                         "results/calibration/report.html and prints the verdict "
                         "(thresholds: docs/calibration.md)");
  auto record = std::make_shared<std::string>();
  auto results = std::make_shared<std::string>();
  cmd->add_option("record", *record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", *results, "Write results here instead of <record>/results");
  cmd->callback([&action, record, results] {
    action = [record, results] { return RunCalibrate(*record, *results); };
  });
}

}  // namespace tubescope::app
