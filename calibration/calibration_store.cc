#include "calibration/calibration_store.h"

#include <string>

#include "core/database/run_store.h"

namespace tubescope {

std::string ToString(Verdict v) {
  switch (v) {
    case Verdict::kGood:
      return "good";
    case Verdict::kMarginal:
      return "marginal";
    case Verdict::kBad:
      return "bad";
  }
  return "?";
}

Verdict ParseVerdict(const std::string& s) {
  if (s == "good") return Verdict::kGood;
  if (s == "marginal") return Verdict::kMarginal;
  return Verdict::kBad;
}

namespace {

constexpr const char* kColumns =
    "SELECT id, run_id, created_utc, yaml_path, inputs_json, quality_json, verdict, "
    "COALESCE(yaml_checksum, '') FROM calibrations";

std::optional<CalibrationRow> ReadOne(Statement& st) {
  if (!st.Step()) return std::nullopt;
  CalibrationRow r;
  std::string verdict;
  st.Read(r.id, r.run_id, r.created_utc, r.yaml_path, r.inputs_json, r.quality_json, verdict,
          r.yaml_checksum);
  r.verdict = ParseVerdict(verdict);
  return r;
}

}  // namespace

std::int64_t CalibrationStore::AddCalibration(const CalibrationRow& row) {
  db_.Execute(
      "INSERT INTO calibrations (run_id, created_utc, yaml_path, inputs_json, quality_json, "
      "verdict, yaml_checksum) VALUES (?, ?, ?, ?, ?, ?, ?)",
      row.run_id, row.created_utc.empty() ? NowUtc() : row.created_utc, row.yaml_path,
      row.inputs_json, row.quality_json, ToString(row.verdict),
      row.yaml_checksum.empty() ? std::nullopt : std::optional<std::string>(row.yaml_checksum));
  return db_.LastInsertRowId();
}

std::optional<CalibrationRow> CalibrationStore::LatestCalibration() const {
  Statement st = db_.Prepare((std::string(kColumns) + " ORDER BY id DESC LIMIT 1").c_str());
  return ReadOne(st);
}

std::optional<CalibrationRow> CalibrationStore::CalibrationWithYaml(
    const std::string& yaml_checksum) const {
  Statement st = db_.Prepare(
      (std::string(kColumns) + " WHERE yaml_checksum = ? ORDER BY id DESC LIMIT 1").c_str());
  st.Bind(yaml_checksum);
  return ReadOne(st);
}

}  // namespace tubescope
