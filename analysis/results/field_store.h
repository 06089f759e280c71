// The fields' part of results/tubescope.db (schema v13, v14): per frame where its field file is,
// which reference and options made it, how many points were followed, the peak hoop strain and
// where, the reference updates so far, and per camera the points tracked / lost, the median
// ZNCC and the frame its subsets are taken from. The field files
// themselves (results/fields/NNNNNN.field) hold the per-point values.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/database/database.h"

namespace tubescope {

struct FieldCameraRow {
  std::string camera;
  int tracked = 0, lost = 0;
  double median_zncc = 0.;
  int reference_frame = 0;  // the frame its subsets were taken from (a reference update's)
};

struct FieldFrameRow {
  int frame = 0;
  int reference_frame = 0;
  std::optional<std::int64_t> run_id;
  // frames.run_id when the field was made: a frame processed again since has a stale field.
  std::optional<std::int64_t> frame_run_id;
  std::string signature;  // the reference and options that made it (stale when they differ)
  std::string path;       // relative to results/
  int points = 0, followed = 0, with_strain = 0;
  std::optional<double> peak_e_hoop, peak_height_mm, peak_angle_deg;
  double seconds = 0.;
  int reference_updates = 0, reanchors = 0;  // since the reference (FrameField)
  std::vector<FieldCameraRow> cameras;
};

class FieldStore {
 public:
  explicit FieldStore(Database& db) : db_(db) {}
  // One transaction: replaces the frame's row and its cameras.
  void Commit(const FieldFrameRow& row);
  // Every frame's row (cameras included), ordered by frame.
  std::vector<FieldFrameRow> Frames() const;
  std::optional<FieldFrameRow> Frame(int frame) const;
  // The latest frame in [first, before) whose field has `signature` (one query).
  std::optional<int> LatestBefore(int before, int first, const std::string& signature) const;

 private:
  Database& db_;
};

}  // namespace tubescope
