// The console's live engine: acquisition and processing on threads of their own,
// controlled by Start / Pause / Stop, with marks and notes into the record's event log. The
// GUI never waits for it: every control returns at once and the engine reports what
// happened through `notify`, called on the engine's threads. No Qt here.
//
// live:   shots from the rig's cameras (RecordShots) into the record, each measured by a
//         LiveProcessor (when the record has a calibration);
// follow: another process acquires into the record; new indexed shots are measured here;
// record: a finished record; nothing runs (marks and notes still go to its log).
#pragma once

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "acquisition/live/shot_recorder.h"
#include "acquisition/live/test_shot.h"
#include "analysis/processing/live_processing.h"
#include "app/console/snapshot.h"

namespace tubescope::console {

enum class Mode { kLive, kFollow, kRecord };
enum class RunState { kIdle, kRunning, kPaused, kFinishing, kStopped };
std::string ToString(RunState s);

struct EngineOptions {
  Mode mode = Mode::kRecord;
  std::filesystem::path record_dir;
  std::filesystem::path rig_yaml;  // live: the rig (the record is created from it)
  CameraFactory factory;           // live: the cameras (AravisCameraFactory())
  double interval_s = 0.;          // 0 = rig.yaml acquisition.interval_s
  int count = 0;                   // shots before it stops by itself; 0 = until Stop
  // The controller's log followed as it grows (LiveProcessingOptions), its offset.
  std::filesystem::path controller_log;
  double log_offset_s = 0.;
};

struct EngineEvent {
  enum Kind { kShot, kMeasured, kState, kError } kind = kState;
  int frame = -1;
  LiveHealth health;  // kShot: camera id -> up
  std::string message;
  std::vector<DriftAlarm> alarms;  // kMeasured
  std::chrono::steady_clock::time_point at = std::chrono::steady_clock::now();
  std::map<std::string, cv::Mat> images;  // kShot: the shot's images as they arrived
};
using EngineNotify = std::function<void(const EngineEvent&)>;

// What the engine did, for the summary printed when the console closes.
struct EngineStats {
  std::vector<RecorderSummary> recorder;  // one per uninterrupted stretch of shots
  std::vector<double> latency_s;          // shot -> measurements committed, per measured shot
  LiveProcessor::Counts counts;
  std::size_t left = 0;  // shots left unmeasured (for `tubescope process`)
};

class Engine {
 public:
  // Live mode prepares the record folder from the rig (throws Error like `acquire`).
  Engine(EngineOptions options, EngineNotify notify);
  ~Engine();  // stops: the frame being measured is finished, the rest stay pending
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  const EngineOptions& options() const { return options_; }
  RunState state() const;
  void Start();  // or resume after Pause
  void Pause();  // after the current shot; measuring goes on
  void Stop();   // no more shots; the shots taken are all measured, then kStopped
  void SetInterval(double seconds);  // from the next shot on
  double interval_s() const;
  // Tags `frame` (default: the latest shot) e.g. "peak of cycle 5"; returns the frame tagged,
  // nullopt before any shot.
  std::optional<int> Mark(const std::string& text, std::optional<int> frame = std::nullopt);
  void Note(const std::string& text, std::optional<int> frame = std::nullopt);  // as Mark
  // Live: a test shot through the rig's cameras (blocks for up to the rig's timeout; not
  // while running). Other modes: the record's latest shot's images.
  std::optional<TestShot> GoNoGoShot();
  EngineStats stats() const;

 private:
  void Supervise();
  void Acquire();
  void Follow();
  void Finish(bool stop);
  void Emit(EngineEvent e);
  std::optional<int> LatestShot() const;

  EngineOptions options_;
  EngineNotify notify_;
  std::unique_ptr<Database> db_;  // events (marks, notes); guarded by mutex_
  std::int64_t run_id_ = 0;
  std::unique_ptr<LiveProcessor> processor_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  RunState state_ = RunState::kIdle;
  bool quit_ = false;
  double interval_s_ = 0.;
  int shots_ = 0;
  std::set<int> followed_;
  EngineStats stats_;  // follow mode: the record's shots already submitted or done
  std::atomic<bool> pause_{false};
  std::thread thread_;
};

}  // namespace tubescope::console
