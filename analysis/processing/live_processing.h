// The live path's processing stage: shots are handed over as they land and
// processed on a thread of their own, so acquisition never waits for a measurement. Between
// the two, a bounded queue of fresh shots; when processing falls behind, the newest shot is
// processed first and the ones pushed out of the queue become backlog, processed whenever no
// fresh shot waits and before Finish() returns (unless stopped: then they stay pending in the
// store and a later `tubescope process` completes them). The calibration is prepared once.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "analysis/fields/virtual_instruments.h"
#include "analysis/monitoring/bulge_watch.h"
#include "analysis/monitoring/rig_drift.h"
#include "analysis/processing/field_processing.h"
#include "analysis/processing/record_processing.h"
#include "core/record/load_history.h"

namespace tubescope {

class EventStore;

struct LiveProcessingOptions {
  ProcessOptions process;          // frame range and jobs are ignored: one frame at a time
  std::size_t queue_capacity = 3;  // fresh shots waiting; older ones become backlog
  int nice = 10;  // the processing thread's niceness (acquisition keeps its schedule on 2 cores)
  // Each frame's bulge about the local axis watched (from its mesh), the onset raised
  // as an event; the baseline of the noise band is this many frames after the first. A run
  // that resumes a record takes the reference and baseline from its first done frames.
  bool watch_bulge = true;
  int bulge_baseline_frames = 3;
  // The controller's log as it grows (e.g. a TestSuite data file written during the test):
  // read again when it changed, stored as the record's loading history (replacing the last),
  // and each frame's cycle taken from it. Empty = none.
  std::filesystem::path controller_log;
  LoadColumns log_columns;
  double log_offset_s = 0.;  // controller clock + offset = the cameras' clock
};

// What the display gets per processed shot.
struct LiveResult {
  FrameProcessResult processed;
  double timestamp_s = 0.;  // the frame's, from the index
  double latency_s = 0.;    // shot (Submit's time point) -> measurements committed
  bool backfilled = false;  // processed from the backlog, not as the newest shot
  std::size_t waiting = 0;  // fresh + backlog left when it finished
  // Drift alarms this shot raised or cleared (rig.yaml drift.alarm_mm), also stored as events
  // with the frame's failure, if any (core/database/event_store.h).
  std::vector<DriftAlarm> alarms;
  // The bulge of this frame (none when not watched or no mesh), whether it is beyond
  // the noise band, the onset event's text when this shot confirmed it; the frame's place in
  // the followed controller log (none outside it or without one) and why it could not be read.
  std::optional<LocalBulge> bulge;
  bool bulge_beyond = false;
  std::string bulge_onset;
  std::optional<FrameLoad> load;
  std::string log_problem;
  // The frame's displacement and strain field (process.fields.enabled): its stored row (points
  // followed, the peak hoop strain and where), or why there is none.
  std::optional<FieldFrameRow> field;
  std::string field_problem;
  // rig.yaml's virtual gauges and extensometers read off that field (in the rig's order; empty
  // without a field or instruments).
  std::vector<std::pair<std::string, GaugeReading>> gauges;
  std::vector<std::pair<std::string, ExtensometerReading>> extensometers;
};
using LiveResultCallback = std::function<void(const LiveResult&)>;

class LiveProcessor {
 public:
  using Clock = std::chrono::steady_clock;
  // Opens its own connection to the record's database; `on_result` runs on the processing
  // thread. Throws like RecordProcessor (no calibration, bad options) and on a bad rig.yaml
  // gauge or extensometer (naming the file and key).
  LiveProcessor(const TestRecord& record, std::int64_t run_id, const LiveProcessingOptions& options,
                LiveResultCallback on_result);
  ~LiveProcessor();  // as Finish(stop = true)
  LiveProcessor(const LiveProcessor&) = delete;
  LiveProcessor& operator=(const LiveProcessor&) = delete;

  // A shot that is in the record's index (never blocks beyond a mutex).
  void Submit(int frame, Clock::time_point shot_time = Clock::now());
  // No more shots. With `stop` false, processes everything submitted, then returns; with
  // `stop` true, finishes the frame in progress only. Returns the frames left unprocessed.
  std::set<int> Finish(bool stop);

  struct Counts {
    int processed = 0, failed = 0, backfilled = 0;
  };
  Counts counts() const;
  // Set when the store failed (StoreError): processing stopped there.
  std::string fatal_error() const;

 private:
  void Run();
  bool Next(int* frame, Clock::time_point* shot_time, bool* backfill);
  void RecordEvents(LiveResult& r);  // throws StoreError
  void WatchBulge(LiveResult& r, EventStore& events);
  void SeedBulgeWatch(int first_live_frame);
  std::optional<TriangleMesh> StoredMesh(int frame) const;
  void FollowLog(LiveResult& r);
  // The frame's field from its decoded images (read again where empty); throws StoreError only.
  void MakeField(LiveResult& r, const std::map<std::string, cv::Mat>& images);

  struct LogState {
    std::filesystem::file_time_type mtime{};
    std::uintmax_t size = 0;
    std::optional<LoadHistory> history;
    std::string problem;  // the last read's error, reported once
  };

  TestRecord record_;
  LiveProcessingOptions options_;
  LiveResultCallback on_result_;
  std::int64_t run_id_;
  DriftWatch drift_;
  BulgeWatch bulge_;
  bool bulge_seeded_ = false;
  LogState log_;
  std::unique_ptr<Database> db_;
  std::unique_ptr<RecordProcessor> processor_;
  std::unique_ptr<FieldMaker> fields_;  // made at the first done frame (the reference)
  VirtualInstruments instruments_;      // rig.yaml's
  void ReadInstruments(const FrameField& field, LiveResult& r) const;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::pair<int, Clock::time_point>> fresh_;
  std::map<int, Clock::time_point> backlog_;
  bool closing_ = false, stopping_ = false;
  std::string fatal_;
  Counts counts_;
  std::thread thread_;
};

}  // namespace tubescope
