// The record's identity, its runs (one row per command run that writes, with the software
// version and the complete options: provenance) and its frames (registered pending, then done
// or failed) in results/tubescope.db. The results of a frame belong to higher layers
// (analysis/results/result_store.h), its shot to acquisition (acquisition/live/shot_store.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/database/database.h"

namespace tubescope {

enum class FrameStatus { kPending, kDone, kFailed };
enum class RunStatus { kRunning, kFinished, kFailed, kInterrupted };

std::string ToString(FrameStatus s);
std::string ToString(RunStatus s);

struct RunInfo {
  std::string command;           // e.g. "process"
  std::string software_version;  // SoftwareVersion()
  std::string options_json = "{}";
};

struct RunRow {
  std::int64_t id = 0;
  RunInfo info;
  std::string started_utc;
  std::string finished_utc;  // empty while running
  RunStatus status = RunStatus::kRunning;
  int pid = 0;
};

struct FrameRow {
  int frame = 0;
  double timestamp_s = 0.;
  FrameStatus status = FrameStatus::kPending;
  std::string reason;  // why it failed
  std::optional<std::int64_t> run_id;
  std::optional<std::int64_t> calibration_id;  // the calibration its results were made with
  // A later attempt (e.g. --force) that failed while this frame's done result was kept: why,
  // by which run (empty when there was none; schema v6).
  std::string retry_failure;
  std::optional<std::int64_t> retry_failure_run_id;
};

// "YYYY-MM-DDTHH:MM:SSZ" now.
std::string NowUtc();

class RunStore {
 public:
  explicit RunStore(Database& db) : db_(db) {}

  // Record identity (single row).
  void SetRecord(const std::string& root_path, const std::string& rig_sha256);
  std::optional<std::string> RecordRoot() const;

  // Runs. BeginRun first marks runs left 'running' by dead processes as interrupted.
  std::int64_t BeginRun(const RunInfo& info);
  void FinishRun(std::int64_t run_id, RunStatus status);
  std::vector<RunRow> Runs() const;
  std::optional<RunRow> Run(std::int64_t run_id) const;

  // Frames. RegisterFrames inserts missing frames as pending (existing rows are kept, their
  // timestamps updated); RegisterFrame inserts one if it is missing and leaves it otherwise.
  void RegisterFrames(const std::vector<std::pair<int, double>>& frame_timestamps);
  void RegisterFrame(int frame, double timestamp_s);
  std::vector<FrameRow> Frames() const;
  std::vector<int> FramesWithStatus(FrameStatus status) const;
  std::optional<FrameRow> Frame(int frame) const;
  FrameCounts CountFrames() const;
  // Sets a registered frame's state (the domain stores call it inside their transactions);
  // throws StoreError when the frame is not registered.
  void SetFrameStatus(int frame, FrameStatus status, std::optional<std::int64_t> run_id,
                      const std::string& reason,
                      std::optional<std::int64_t> calibration_id = std::nullopt);
  // Records a failed retry beside a done frame's kept result (status and results unchanged).
  void SetRetryFailure(int frame, std::int64_t run_id, const std::string& reason);

 private:
  Database& db_;
};

}  // namespace tubescope
