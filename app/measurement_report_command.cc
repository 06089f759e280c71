#include <CLI/CLI.hpp>

#include <cstdio>

#include <fmt/core.h>

#include "analysis/processing/record_processing.h"
#include "analysis/results/field_store.h"
#include "app/commands.h"
#include "app/measurement_inputs.h"
#include "app/number_list.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "reports/measurement_report.h"

namespace tubescope::app {
namespace {

int Run(const std::string& record_dir, const std::string& results, const std::string& out,
        const std::string& stationary) {
  const TestRecord record = TestRecord::Open(record_dir, results);
  auto db = Database::Open(record.database_path());
  const MeasurementReportInputs in = MeasurementInputs(record, *db, stationary);
  const MeasurementReport report = BuildMeasurementReport(record, *db, in);
  const auto csvs = WriteMeasurementReport(report, out);
  std::printf("wrote %s and %zu tables as CSV beside it (%s ...)\n", out.c_str(), csvs.size(),
              csvs.front().filename().c_str());
  for (const ReportTable& t : report.tables) {
    std::printf("  %-40s %zu rows%s\n", t.title.c_str(), t.rows.size(),
                t.rows.empty() && !t.notes.empty() ? (": " + t.notes.front()).c_str() : "");
  }
  return 0;
}

}  // namespace

MeasurementReportInputs MeasurementInputs(const TestRecord& record, Database& db,
                                          const std::string& stationary) {
  const auto frames = FieldStore(db).Frames();
  if (frames.empty()) {
    throw Error(record.root().string() +
                ": no frame has a field; run `tubescope process` (without --no-fields) first");
  }
  const auto run = frames.back().run_id ? RunStore(db).Run(*frames.back().run_id) : std::nullopt;
  if (!run) {
    throw Error(fmt::format("{}: the run that made frame {}'s field is not recorded",
                            record.database_path().string(), frames.back().frame));
  }
  MeasurementReportInputs in;
  in.fields = ProcessOptionsFromJson(run->info.options_json).fields;
  in.software_version = run->info.software_version;
  if (!stationary.empty()) {
    in.stationary =
        ParseClosedFrameRange(stationary, "--stationary", "the first and last stationary frame");
  }
  return in;
}

std::optional<MeasurementReportInputs> MeasurementInputsIfAny(const TestRecord& record,
                                                              Database& db,
                                                              const std::string& stationary) {
  if (FieldStore(db).Frames().empty() ||
      !std::filesystem::is_regular_file(record.calibration_yaml_path())) {
    return std::nullopt;
  }
  return MeasurementInputs(record, db, stationary);
}

void RegisterMeasurementReport(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "measurement-report",
      "The tables a test report or a paper is accepted with (iDICs Good Practices Guide for "
      "DIC, 2018), from the record: cameras and lenses, stereo geometry, field of view and "
      "image scale, the analysis settings, the noise floor of stationary shots, and the bias "
      "between the pairs where they overlap before and after the stagger correction; Markdown "
      "with a CSV per table (docs/reports.md)");
  struct Args {
    std::string record, results, out, stationary;
  };
  auto a = std::make_shared<Args>();
  AddRecordArguments(*cmd, a->record, a->results);
  cmd->add_option("--out", a->out,
                  "Markdown file to write; each table also as <stem>_<table>.csv beside it")
      ->required();
  cmd->add_option("--stationary", a->stationary,
                  "A:B, stationary shots taken before loading (each with a field), for the noise "
                  "floor");
  cmd->callback(
      [&action, a] { action = [a] { return Run(a->record, a->results, a->out, a->stationary); }; });
}

}  // namespace tubescope::app
