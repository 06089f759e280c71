// `tubescope gauge-log import`: a strain gauge logger's export into the record's database,
// joined to the frames by a clock offset, given or estimated against the virtual gauges of the
// same names (docs/tracking.md, "Against real gauges").
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/core.h>

#include "analysis/fields/virtual_instruments.h"
#include "app/commands.h"
#include "core/database/database.h"
#include "core/database/gauge_log_store.h"
#include "core/record/load_history.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "reports/field_frames.h"

namespace tubescope::app {
namespace {

struct GaugeImportArgs {
  std::string record, results, csv, sync;
  GaugeLogColumns columns;
  double offset_s = 0.;
};

// A channel's finite samples as a signal EstimateClockOffset reads (its "displacement").
std::vector<LoadSample> ChannelSamples(const GaugeLog& log, std::size_t c) {
  std::vector<LoadSample> out;
  for (std::size_t i = 0; i < log.time_s.size(); ++i) {
    const double v = log.channels[c].strain[i];
    if (std::isfinite(v)) out.push_back({log.time_s[i], 1e6 * v, std::nullopt, std::nullopt});
  }
  return out;
}

// The offset that best lines a channel up with its virtual gauge (rig.yaml gauges: of the same
// name) over the frames with a field; the best-correlated of the channels that have one.
OffsetEstimate AutoOffset(const TestRecord& record, Database& db, const VirtualInstruments& in,
                          const GaugeLog& log, std::string* channel) {
  const FieldFrames frames(record, db);
  std::vector<FrameField> fields;
  for (const FieldFrameRef& f : frames.frames()) fields.push_back(frames.Load(f));
  OffsetEstimate best;
  best.message = "needs a logger channel named as one of the rig's gauges (rig.yaml gauges:)";
  for (std::size_t c = 0; c < log.channels.size(); ++c) {
    const auto g = std::find_if(in.gauges.begin(), in.gauges.end(),
                                [&](const GaugeSpec& s) { return s.name == log.channels[c].name; });
    if (g == in.gauges.end()) continue;
    std::vector<FrameSignal> signal;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const GaugeReading r = ReadGauge(*g, fields[k]);
      if (r.strain) signal.push_back({frames.frames()[k].timestamp_s, 1e6 * *r.strain});
    }
    const OffsetEstimate e = EstimateClockOffset(ChannelSamples(log, c), signal);
    if (e.ok && (!best.ok || e.correlation > best.correlation)) best = e, *channel = g->name;
    if (!e.ok && !best.ok) best.message = e.message;
  }
  return best;
}

int RunGaugeImport(const GaugeImportArgs& a) {
  const TestRecord record = TestRecord::Open(a.record, a.results);
  StoredGaugeLog s;
  s.log = ReadGaugeLog(a.csv, a.columns);  // throws before anything is written
  s.offset_s = a.offset_s;
  const GaugeLog& log = s.log;
  if (log.time_s.empty()) throw Error(a.csv + ": the gauge log has no data rows");
  const VirtualInstruments in = CollectInstruments(record.rig(), record.rig_path(), {}, {});
  record.PrepareResults();
  auto db = Database::Open(record.database_path());
  if (a.sync == "auto") {
    std::string channel;
    const OffsetEstimate e = AutoOffset(record, *db, in, log, &channel);
    if (!e.ok) throw Error(a.record + ": --sync auto " + e.message + " (or give --offset)");
    s.offset_s = e.offset_s, s.sync = "auto";
    s.sync_note = fmt::format(
        "channel {} against its virtual gauge: correlation {:.5f} over {} frames at {:+.3f} s "
        "(within 0.01 of it: {:+.3f} to {:+.3f} s)",
        channel, e.correlation, e.frames, e.offset_s, e.low_s, e.high_s);
    std::printf("clock offset: %s\n", s.sync_note.c_str());
  }
  GaugeLogStore(*db).Replace(s);
  std::printf("%s (%s layout): %zu samples over %.1f s of the logger's clock, %zu channels:",
              log.source.c_str(), log.layout.c_str(), log.time_s.size(),
              log.time_s.back() - log.time_s.front(), log.channels.size());
  for (const GaugeChannel& c : log.channels) {
    const bool mapped = std::any_of(in.gauges.begin(), in.gauges.end(),
                                    [&](const GaugeSpec& g) { return g.name == c.name; });
    std::printf(" %s (%s%s)", c.name.c_str(),
                c.unit.empty() ? a.columns.default_unit.c_str() : c.unit.c_str(),
                mapped ? ", beside its virtual gauge" : "");
  }
  std::printf(
      "\n  clock offset %+.3f s (logger + offset = cameras)\nstored in %s (replacing any "
      "earlier import)\n",
      s.offset_s, record.database_path().string().c_str());
  return 0;
}

}  // namespace

void RegisterGaugeLog(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "gauge-log",
      "Physical strain gauges beside the virtual ones: import a data logger's CSV export "
      "(docs/tracking.md, \"Against real gauges\")");
  cmd->require_subcommand(1);
  auto* imp = cmd->add_subcommand(
      "import",
      "Read a strain gauge logger's export (title lines, a header, a units row or units in the "
      "header; comma, tab, semicolon or blank separated; decimal point or comma) and store it "
      "in the record's database, replacing an earlier import");
  imp->footer(
      "A channel is a column in a strain unit (µε, ue, microstrain, µm/m, mm/mm, m/m, %), or any "
      "column without a unit when --unit is given. A channel named as one of rig.yaml's gauges: "
      "is drawn beside that virtual gauge by `tubescope report` and exported beside it by "
      "`export --gauges-csv`.");
  auto a = std::make_shared<GaugeImportArgs>();
  imp->add_option("record", a->record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  imp->add_option("--results", a->results, "Results folder used instead of <record>/results");
  imp->add_option("--csv", a->csv, "The logger's export")->required()->check(CLI::ExistingFile);
  imp->add_option("--time", a->columns.time, "Time column (name or 1-based index)");
  imp->add_option("--unit", a->columns.default_unit,
                  "Strain unit of the columns that give none (e.g. ue, mm/mm)");
  auto* offset = imp->add_option("--offset", a->offset_s,
                                 "Seconds added to the logger's clock to get the cameras' "
                                 "(frames/index.csv timestamp_s)")
                     ->capture_default_str();
  imp->add_option("--sync", a->sync,
                  "auto: estimate the offset by correlating each channel with its virtual gauge "
                  "(rig.yaml gauges: of the same name) over the frames with a field")
      ->check(CLI::IsMember({"auto"}))
      ->excludes(offset);
  imp->callback([&action, a] { action = [a] { return RunGaugeImport(*a); }; });
}

}  // namespace tubescope::app
