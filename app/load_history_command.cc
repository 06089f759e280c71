// `tubescope load-history import`: the loading frame's log into the record's database
// (docs/load-history.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>

#include <Eigen/Core>
#include <fmt/core.h>

#include "analysis/results/result_store.h"
#include "analysis/surface/specimen_frame.h"
#include "app/commands.h"
#include "core/database/database.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/version.h"

namespace tubescope::app {
namespace {

struct ImportArgs {
  std::string record, results, csv, sync;
  LoadColumns columns;
  double offset_s = 0.;
};

// Per processed frame, the top's lateral position along the specimen's X axis (the laser axis
// across the first processed frame's axis) on the corrected cylinder's straight axis, at the
// specimen's height (rig.yaml specimen.height_mm, else 1000 mm): what the actuator moves.
std::vector<FrameSignal> MeasuredTopSway(const TestRecord& record, Database& db) {
  const ResultStore results(db);
  const double h = record.rig().specimen.height_mm.value_or(1000.);
  std::vector<FrameSignal> out;
  std::optional<Eigen::Vector3d> x;  // the first measured frame's specimen X axis
  for (const FrameRow& f : RunStore(db).Frames()) {
    if (f.status != FrameStatus::kDone) continue;
    for (const CylinderRow& c : results.Cylinders(f.frame)) {
      if (c.method != Method::kCorrected) continue;
      CylinderFit fit;
      fit.axis = Eigen::Vector3d(c.axis[0], c.axis[1], c.axis[2]);
      fit.point = Eigen::Vector3d(c.origin[0], c.origin[1], c.origin[2]);
      if (!x) x = MakeSpecimenFrame(fit, record.rig().specimen, record.rig().lasers).x_world;
      out.push_back({f.timestamp_s, (fit.point + h * fit.axis).dot(*x)});
    }
  }
  return out;
}

int RunImport(const ImportArgs& a) {
  const TestRecord record = TestRecord::Open(a.record, a.results);
  StoredLoadHistory s;
  s.history = ReadControllerLog(a.csv, a.columns);  // throws before anything is written
  s.offset_s = a.offset_s;
  s.sync = "offset";
  const LoadHistory& h = s.history;
  if (h.samples.empty()) throw Error(a.csv + ": the controller log has no data rows");
  record.PrepareResults();
  auto db = Database::Open(record.database_path());
  if (a.sync == "auto") {
    const OffsetEstimate e = EstimateClockOffset(h.samples, MeasuredTopSway(record, *db));
    if (!e.ok) {
      throw Error(a.record + ": --sync auto " + e.message +
                  " (process the record first, or give --offset)");
    }
    s.offset_s = e.offset_s;
    s.sync = "auto";
    // Misfit 1 - r^2: the runner-up's against the best's (a periodic history repeats a cycle on).
    const double misfit = 1. - e.correlation * e.correlation;
    const bool other = e.runner_up_correlation > -1.;
    const double ratio =
        other ? (1. - e.runner_up_correlation * e.runner_up_correlation) / std::max(misfit, 1e-9)
              : 0.;
    s.sync_note = fmt::format(
        "correlation {:.5f} over {} frames at {:+.3f} s (within 0.01 of it: {:+.3f} to {:+.3f} "
        "s); {}",
        e.correlation, e.frames, e.offset_s, e.low_s, e.high_s,
        other ? fmt::format("the best offset one frame interval or more away, {:+.3f} s, "
                            "correlates {:.5f} (misfit {:.0f}x the best's)",
                            e.runner_up_offset_s, e.runner_up_correlation, ratio)
              : std::string("no offset one frame interval or more away keeps the frames in the log"));
    std::printf("clock offset from the measured top sway: %s%s\n", s.sync_note.c_str(),
                other && ratio < 4.
                    ? "; AMBIGUOUS: another offset fits almost as well, give --offset"
                    : "");
  }
  RunStore runs(*db);
  const auto run = runs.BeginRun(
      {"load-history import", SoftwareVersion(),
       fmt::format(R"({{"csv":"{}","offset_s":{},"sync":"{}"}})", h.source, s.offset_s,
                   s.sync)});
  LoadHistoryStore(*db).Replace(s, run);
  runs.FinishRun(run, RunStatus::kFinished);

  auto unit = [](const std::string& u, const char* assumed) {
    return u.empty() ? fmt::format("not given: {} assumed", assumed) : u;
  };
  double dmin = 1e300, dmax = -1e300;
  for (const LoadSample& p : h.samples) {
    dmin = std::min(dmin, p.displacement_mm), dmax = std::max(dmax, p.displacement_mm);
  }
  std::printf("%s (%s layout): %zu samples over %.1f s of the controller's clock\n",
              h.source.c_str(), h.layout.c_str(), h.samples.size(),
              h.samples.back().time_s - h.samples.front().time_s);
  std::printf("  time '%s' (%s), displacement '%s' (%s, %.3f to %.3f mm)", h.time_column.c_str(),
              unit(h.time_unit, "s").c_str(), h.displacement_column.c_str(),
              unit(h.displacement_unit, "mm").c_str(), dmin, dmax);
  if (!h.load_column.empty()) {
    std::printf(", load '%s' (%s)", h.load_column.c_str(), unit(h.load_unit, "kN").c_str());
  }
  if (!h.cycle_column.empty()) std::printf(", cycle '%s'", h.cycle_column.c_str());
  std::printf("\n");
  std::vector<FrameTime> times;
  for (const FrameEntry& e : record.Frames()) times.push_back({e.frame, e.timestamp_s});
  const auto joined = JoinFrames(h.samples, s.offset_s, times, 0.);
  const auto inside = std::count_if(joined.begin(), joined.end(),
                                    [](const FrameLoad& f) { return f.in_log; });
  int cycles = 0;
  for (const FrameLoad& f : joined) cycles = std::max(cycles, f.cycle);
  std::printf("  clock offset %+.3f s (controller + offset = cameras): %td of %zu frames inside "
              "the log, %d cycles\n",
              s.offset_s, inside, joined.size(), cycles);
  std::printf("stored in %s (replacing any earlier import)\n",
              record.database_path().string().c_str());
  return 0;
}

}  // namespace

void RegisterLoadHistory(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "load-history",
      "The loading frame's log joined to the frames: import a controller's CSV export (load, "
      "displacement, cycle; docs/load-history.md)");
  cmd->require_subcommand(1);
  auto* imp = cmd->add_subcommand(
      "import",
      "Read a controller's export (title lines, a header, a units row or units in the header; "
      "comma, tab, semicolon or blank separated; decimal point or comma; MTS 793 and MTS "
      "TestSuite layouts) and store it in the record's database, replacing an earlier import");
  imp->footer(
      "Columns by header name or 1-based index; without them, by name (time; displacement, "
      "position, stroke, extension; load, force; cycle, count). Units are converted to s, mm "
      "and kN (in, lbf, kip, N, ms, min ... understood). `tubescope export --frames-csv` then "
      "lists each frame's load, displacement, cycle and half-cycle.");
  auto a = std::make_shared<ImportArgs>();
  imp->add_option("record", a->record, "Test record folder")->required()->check(CLI::ExistingDirectory);
  imp->add_option("--results", a->results, "Results folder used instead of <record>/results");
  imp->add_option("--csv", a->csv, "The controller's export")->required()->check(CLI::ExistingFile);
  imp->add_option("--time", a->columns.time, "Time column (name or 1-based index)");
  imp->add_option("--displacement", a->columns.displacement, "Actuator displacement column");
  imp->add_option("--load", a->columns.load, "Load column");
  imp->add_option("--cycle", a->columns.cycle, "Cycle count column");
  auto* offset = imp->add_option("--offset", a->offset_s,
                                 "Seconds added to the controller's clock to get the cameras' "
                                 "(frames/index.csv timestamp_s)")
                     ->capture_default_str();
  imp->add_option("--sync", a->sync,
                  "auto: estimate the offset by correlating the log's displacement with the top "
                  "sway the processed frames measured (their corrected cylinders); prints how "
                  "well it is determined")
      ->check(CLI::IsMember({"auto"}))
      ->excludes(offset);
  imp->callback([&action, a] { action = [a] { return RunImport(*a); }; });
}

}  // namespace tubescope::app
