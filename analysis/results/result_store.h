// Processing's part of results/tubescope.db: per frame the measurements, artifacts, stagger
// (one row per moved pair), cylinders and stage timings. A frame's results are replaced and
// the frame marked done in one transaction, so a killed run leaves every frame either whole
// or untouched.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/database/database.h"
#include "core/record/measurement.h"

namespace tubescope {

class ResultStore {
 public:
  explicit ResultStore(Database& db) : db_(db) {}

  // One transaction: replaces the frame's previous results and marks it done (with its run
  // and calibration).
  void CommitFrame(const FrameRows& result);
  // One transaction. A frame that is done keeps its results and state; the failure is
  // recorded beside them (FrameRow::retry_failure) and true is returned. Any other frame is
  // marked failed with the reason (false).
  bool MarkFrameFailed(int frame, std::int64_t run_id, const std::string& reason);
  // Back to pending, results removed (for --force).
  void ResetFrame(int frame);

  std::vector<Measurement> Measurements(std::optional<int> frame = std::nullopt) const;
  std::vector<Artifact> Artifacts(int frame) const;
  std::vector<Stagger> FrameStagger(int frame) const;  // ordered by pair
  // Every frame's estimates by method, ordered by frame, pair, method.
  std::vector<std::pair<int, StaggerEstimateRow>> StaggerEstimates() const;
  std::vector<CylinderRow> Cylinders(int frame) const;
  // Stage timings of a run: of one frame, or (nullopt) those of the whole run.
  void AddTiming(std::int64_t run_id, std::optional<int> frame, const StageTiming& timing);
  std::vector<StageTiming> Timings(std::int64_t run_id, std::optional<int> frame) const;

 private:
  void ClearFrameResults(int frame);
  Database& db_;
};

}  // namespace tubescope
