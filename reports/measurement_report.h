// The measurement report a test report or a paper is accepted with (docs/reports.md, "The
// measurement report"): the tables of the iDICs Good Practices Guide for DIC (2018) filled from
// the record itself (hardware, geometry, analysis settings, noise floor) and what only a
// two-pair rig can give, the bias between the pairs where their points overlap, before and
// after the stagger correction. Markdown, with a CSV per table.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/fields/field_options.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

struct ReportTable {
  std::string name;   // the CSV's suffix: cameras, pairs, analysis, noise_floor, pair_bias
  std::string title;  // the Markdown heading
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;  // lines under the table
};

struct MeasurementReport {
  std::string record;    // the record folder
  std::string software;  // the version that made the fields
  std::vector<ReportTable> tables;
};

struct MeasurementReportInputs {
  // The run that made the fields: its options and software version.
  FieldOptions fields;
  std::string software_version;
  // Stationary frames (first, last) for the noise floor; none: that table says how to get it.
  std::optional<std::pair<int, int>> stationary;
};

// The report of `record` (its calibration, the fields and the stagger rows of its database).
// Throws Error naming the record when it has no calibration or no field.
MeasurementReport BuildMeasurementReport(const TestRecord& record, Database& db,
                                         const MeasurementReportInputs& in);

std::string ToMarkdown(const MeasurementReport& report);
// The tables as an HTML section of the report (<h2>, a table and its notes per table).
std::string ToHtml(const MeasurementReport& report);
std::string ToCsv(const ReportTable& table);

// Writes `file` (Markdown) and beside it <stem>_<table>.csv per table, atomically each; returns
// the CSVs written. Error naming the file that cannot be written.
std::vector<std::filesystem::path> WriteMeasurementReport(const MeasurementReport& report,
                                                          const std::filesystem::path& file);

}  // namespace tubescope
