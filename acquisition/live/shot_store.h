// Live acquisition's part of results/tubescope.db (schema v4): the record's clock, one row per
// shot (which of the rig's cameras delivered) and per-camera statistics of every acquisition
// run.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/database/database.h"

namespace tubescope {

// One live shot: which of the rig's cameras delivered a buffer.
struct ShotRow {
  int frame = 0;
  std::optional<std::int64_t> run_id;
  int cameras_expected = 0, cameras_ok = 0;
  std::string missing;            // comma-separated camera ids that did not arrive
  std::optional<double> skew_ms;  // spread of the buffers' timestamps
  bool complete() const { return cameras_ok == cameras_expected; }
};

// Per acquisition run and camera.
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

class ShotStore {
 public:
  explicit ShotStore(Database& db) : db_(db) {}

  // The clock: the first shot's wall time, set once; shots' timestamp_s count from it.
  std::optional<double> AcquisitionClock() const;
  double SetAcquisitionClockIfUnset(double t0_unix_s);  // returns the clock in force
  // Registers the frame (pending) and its shot row in one transaction.
  void RecordShot(const ShotRow& shot, double timestamp_s);
  std::vector<ShotRow> Shots() const;
  // Replaces the run's row for that camera.
  void SetCameraStats(std::int64_t run_id, const CameraStatsRow& stats);
  std::vector<CameraStatsRow> CameraStats(std::int64_t run_id) const;

 private:
  Database& db_;
};

}  // namespace tubescope
