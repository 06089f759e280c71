// Calibrations in results/tubescope.db (schema v2): one row per `tubescope calibrate` run that
// wrote results/calibration.yaml, with its inputs, quality and verdict; the frames processed
// with it point to it (frames.calibration_id).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "calibration/verdict.h"
#include "core/database/database.h"

namespace tubescope {

struct CalibrationRow {
  std::int64_t id = 0;
  std::optional<std::int64_t> run_id;
  std::string created_utc;
  std::string yaml_path;     // relative to results/
  std::string inputs_json;   // the views used, options
  std::string quality_json;  // per camera / pair errors, coverage, residuals
  Verdict verdict = Verdict::kGood;
  std::string yaml_checksum;  // of its calibration.yaml (FileChecksum, schema v5; empty before)
};

class CalibrationStore {
 public:
  explicit CalibrationStore(Database& db) : db_(db) {}

  std::int64_t AddCalibration(const CalibrationRow& row);
  std::optional<CalibrationRow> LatestCalibration() const;
  // The newest calibration whose calibration.yaml had this checksum (core/util/checksum.h; the file
  // a run uses is the one `calibrate` wrote), if any.
  std::optional<CalibrationRow> CalibrationWithYaml(const std::string& yaml_checksum) const;

 private:
  Database& db_;
};

}  // namespace tubescope
