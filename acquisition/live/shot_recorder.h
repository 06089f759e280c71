// Live acquisition into a test record: every interval, trigger all the rig's
// cameras, collect one buffer each with a timeout, check that the buffers' timestamps agree,
// and write the shot as frames/NNNNNN/<cam>.png plus its row in frames/index.csv (columns
// frame,timestamp_s,cameras,complete; the last two are extra columns the format allows).
// Every file is written atomically (temporary file, fsync, rename) and index.csv is rewritten
// atomically after the shot's images, so a killed process leaves every indexed shot
// readable. A shot with a missing camera is kept with the cameras that arrived and marked
// incomplete (index.csv `complete` = 0, and the store's `shots` table). A camera that stops
// answering is reopened in the background with back-off while the others go on; its drop,
// reconnect and start-up failure are events in the record's log (core/database/event_store.h).
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "acquisition/live/camera_source.h"
#include "acquisition/live/shot_store.h"
#include "core/record/rig.h"
#include "core/util/options.h"
#include "core/util/stop_flag.h"

namespace tubescope {

struct RecorderOptions {
  double interval_s = 0.;                   // 0 = rig.yaml acquisition.interval_s
  int count = 0;                            // shots to take; 0 = until stopped
  int timeouts_before_reconnect = 2;  // consecutive missed buffers before a camera is reopened
  double reconnect_first_s = 0.5, reconnect_max_s = 30.;  // back-off between reopen attempts
  double startup_retry_s = 6.;  // keep trying to open a camera at start-up for this long

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("interval_s", s.interval_s);
    v("count", s.count);
    v("timeouts_before_reconnect", s.timeouts_before_reconnect);
    v("reconnect_first_s", s.reconnect_first_s);
    v("reconnect_max_s", s.reconnect_max_s);
    v("startup_retry_s", s.startup_retry_s);
  }
  void Check() const;
};

// Opens and returns the rig camera's source (not started). Throws CameraError.
using CameraFactory = std::function<std::unique_ptr<CameraSource>(const Camera& camera)>;
// The real one: Aravis, by serial number from rig.yaml.
CameraFactory AravisCameraFactory();

struct CameraHealth {
  std::string id;
  bool up = false;
  CameraStatsRow stats;
};

struct ShotResult {
  int frame = 0;
  double timestamp_s = 0.;
  int cameras_ok = 0, cameras_expected = 0;
  std::vector<std::string> missing;
  double skew_ms = 0.;
  bool skew_exceeded = false;
  bool late = false;  // the shot started later than its tick (the previous one took too long)
  // When the cameras were triggered, and how long after the shot's scheduled tick.
  std::chrono::steady_clock::time_point triggered_at;
  double start_delay_ms = 0.;
  std::vector<CameraHealth> cameras;
  // The images as they arrived (camera id -> image; shared, not copied), for a display that
  // should not decode the PNGs again. Valid after the callback returns (reference counted).
  std::map<std::string, cv::Mat> images;
};
using ShotCallback = std::function<void(const ShotResult&)>;

struct RecorderSummary {
  std::int64_t run_id = 0;
  int shots = 0, complete = 0, incomplete = 0, late = 0, skew_exceeded = 0;
  int first_frame = 0;
  double seconds = 0., cpu_seconds = 0.;
  // Trigger time after the scheduled tick over the shots (the schedule's jitter).
  double start_delay_median_ms = 0., start_delay_p99_ms = 0., start_delay_max_ms = 0.;
  std::vector<CameraStatsRow> cameras;
};

// Creates `record_dir` with a copy of `rig_yaml` and an empty frames/ (or, when it exists
// with the same rig.yaml bytes, leaves it for resuming). Throws Error naming the folder when
// it exists with another rig.yaml or is not a record.
void PrepareRecordForAcquisition(const std::filesystem::path& record_dir,
                                 const std::filesystem::path& rig_yaml);

// Captures into the record (numbering after its last indexed frame). The database
// (results/tubescope.db) gets the run, the clock, the shots and per-camera statistics.
// Throws CameraError when no camera can be started at all. `stop` (e.g. set by SIGINT): no
// shot after the current one.
RecorderSummary RecordShots(const std::filesystem::path& record_dir, const CameraFactory& factory,
                            const RecorderOptions& options, const ShotCallback& on_shot = {},
                            StopFlag stop = {});

}  // namespace tubescope
