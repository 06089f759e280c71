// The record's SQLite database (results/tubescope.db) behind our own interface.
// Schema versioned with PRAGMA user_version and forward migrations (store_schema.cc),
// WAL journal, foreign keys on. Every frame's results are written in one transaction,
// so a killed run never leaves a half-written frame. Schema: docs/database.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tubescope {

enum class FrameStatus { kPending, kDone, kFailed };
enum class Method { kUncorrected, kCorrected };
enum class Estimator { kMesh, kFit };
enum class RunStatus { kRunning, kFinished, kFailed, kInterrupted };
enum class Verdict { kGood, kMarginal, kBad };

std::string ToString(FrameStatus s);
std::string ToString(Method m);
std::string ToString(Estimator e);
std::string ToString(RunStatus s);
std::string ToString(Verdict v);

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
};

struct FrameCounts {
  int pending = 0, done = 0, failed = 0;
  int total() const { return pending + done + failed; }
};

struct Measurement {
  int frame = 0;
  double height_mm = 0.;
  double diameter_mm = 0.;
  Method method = Method::kCorrected;
  Estimator estimator = Estimator::kMesh;
  std::optional<double> fit_residual_mm;
};

// A cloud or mesh written for a frame (path relative to results/).
struct Artifact {
  std::string kind;  // e.g. "cloud_A", "cloud_merged", "mesh"
  std::string path;
  std::int64_t point_count = 0;
  std::int64_t face_count = 0;
};

struct Stagger {
  double px_mm = 0., pz_mm = 0.;
  std::optional<double> residual_mm;
  int slices = 0;
};

// The fitted cylinder of a frame (world frame): unit axis from base to top, the specimen
// frame's origin (axis point on the base plane), radius. Schema v3.
struct CylinderRow {
  Method method = Method::kCorrected;
  double axis[3] = {0., 1., 0.};
  double origin[3] = {0., 0., 0.};
  double radius_mm = 0.;
  double rms_mm = 0.;
  std::int64_t points = 0;
};

struct StageTiming {
  std::string stage;
  double seconds = 0.;
};

// Everything a processed frame produces, committed atomically.
struct FrameResult {
  int frame = 0;
  std::int64_t run_id = 0;
  std::vector<Measurement> measurements;
  std::vector<Artifact> artifacts;
  std::optional<Stagger> stagger;
  std::vector<StageTiming> timings;
  std::vector<CylinderRow> cylinders;  // schema v3
};

// One live shot (schema v4): which of the rig's cameras delivered a buffer.
struct ShotRow {
  int frame = 0;
  std::optional<std::int64_t> run_id;
  int cameras_expected = 0, cameras_ok = 0;
  std::string missing;            // comma-separated camera ids that did not arrive
  std::optional<double> skew_ms;  // spread of the buffers' timestamps
  bool complete() const { return cameras_ok == cameras_expected; }
};

// Per acquisition run and camera (schema v4).
struct CameraStatsRow {
  std::string camera, serial;
  std::int64_t shots_ok = 0, failures = 0, incomplete_buffers = 0, reconnects = 0;
  std::int64_t resent_packets = 0, missing_packets = 0;
  double max_skew_ms = 0.;
  std::int64_t bytes = 0;
  double seconds = 0.;  // time the camera was being acquired from
  std::string last_error;
  double bandwidth_mb_s() const { return seconds > 0. ? bytes / seconds / 1e6 : 0.; }
};

struct CalibrationRow {
  std::int64_t id = 0;
  std::optional<std::int64_t> run_id;
  std::string created_utc;
  std::string yaml_path;     // relative to results/
  std::string inputs_json;   // the views used, options
  std::string quality_json;  // per camera / pair errors, coverage, residuals
  Verdict verdict = Verdict::kGood;
};

// What a read-only look at a database finds (for `tubescope info`).
struct StoreStatus {
  bool exists = false;
  int schema_version = 0;
  int latest_schema_version = 0;
  std::string integrity;  // "ok" or SQLite's complaint
  FrameCounts frames;
  int runs = 0;
  int calibrations = 0;
  int measurements = 0;
};

class Store {
 public:
  struct Options {
    // Migrate no further than this version (tests of the migrations); 0 = latest.
    int target_version = 0;
    int busy_timeout_ms = 10000;
  };

  // Opens or creates the database (":memory:" allowed) and migrates it forward.
  // Throws StoreError naming the file on failure, or if the file is newer than this build.
  static std::unique_ptr<Store> Open(const std::filesystem::path& path, const Options& options);
  static std::unique_ptr<Store> Open(const std::filesystem::path& path) {
    return Open(path, Options{});
  }
  // Read-only inspection, never creates or migrates anything.
  static StoreStatus Inspect(const std::filesystem::path& path);
  static int LatestSchemaVersion();

  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::filesystem::path& path() const;
  int SchemaVersion() const;
  std::string IntegrityCheck() const;  // "ok" when healthy

  // Record identity (single row).
  void SetRecord(const std::string& root_path, const std::string& rig_sha256);
  std::optional<std::string> RecordRoot() const;

  // Runs. BeginRun first marks runs left 'running' by dead processes as interrupted.
  std::int64_t BeginRun(const RunInfo& info);
  void FinishRun(std::int64_t run_id, RunStatus status);
  std::vector<RunRow> Runs() const;
  void AddTiming(std::int64_t run_id, std::optional<int> frame, const StageTiming& timing);
  std::vector<StageTiming> Timings(std::int64_t run_id, std::optional<int> frame) const;

  // Frames. RegisterFrames inserts missing frames as pending (existing rows are kept).
  void RegisterFrames(const std::vector<std::pair<int, double>>& frame_timestamps);
  std::vector<FrameRow> Frames() const;
  std::vector<int> FramesWithStatus(FrameStatus status) const;
  std::optional<FrameRow> Frame(int frame) const;
  FrameCounts CountFrames() const;
  // One transaction: replaces the frame's previous results and marks it done.
  void CommitFrame(const FrameResult& result);
  // One transaction: removes previous results, marks failed with the reason.
  void MarkFrameFailed(int frame, std::int64_t run_id, const std::string& reason);
  // Back to pending, results removed (for --force).
  void ResetFrame(int frame);

  std::vector<Measurement> Measurements(std::optional<int> frame = std::nullopt) const;
  std::vector<Artifact> Artifacts(int frame) const;
  std::optional<Stagger> FrameStagger(int frame) const;
  std::vector<CylinderRow> Cylinders(int frame) const;

  // Live acquisition (schema v4). The clock: the first shot's wall time, set once; shots'
  // timestamp_s count from it. RecordShot registers the frame (pending) and its shot row in
  // one transaction; SetCameraStats replaces the run's row for that camera.
  std::optional<double> AcquisitionClock() const;
  double SetAcquisitionClockIfUnset(double t0_unix_s);  // returns the clock in force
  void RecordShot(const ShotRow& shot, double timestamp_s);
  std::vector<ShotRow> Shots() const;
  void SetCameraStats(std::int64_t run_id, const CameraStatsRow& stats);
  std::vector<CameraStatsRow> CameraStats(std::int64_t run_id) const;

  // Calibrations.
  std::int64_t AddCalibration(const CalibrationRow& row);
  std::optional<CalibrationRow> LatestCalibration() const;

 private:
  struct Impl;
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubescope
