#include "acquisition/live/shot_store.h"

#include "core/database/run_store.h"

namespace tubescope {

std::optional<double> ShotStore::AcquisitionClock() const {
  Statement st = db_.Prepare("SELECT t0_unix_s FROM acquisition_clock WHERE id = 1");
  if (!st.Step()) return std::nullopt;
  return st.Real(0);
}

double ShotStore::SetAcquisitionClockIfUnset(double t0_unix_s) {
  db_.Execute("INSERT OR IGNORE INTO acquisition_clock (id, t0_unix_s, t0_utc) VALUES (1, ?, ?)",
              t0_unix_s, NowUtc());
  return *AcquisitionClock();
}

void ShotStore::RecordShot(const ShotRow& shot, double timestamp_s) {
  db_.Transaction([&] {
    RunStore(db_).RegisterFrame(shot.frame, timestamp_s);
    db_.Execute(
        "INSERT OR REPLACE INTO shots (frame, run_id, cameras_expected, cameras_ok, missing, "
        "skew_ms, complete) VALUES (?, ?, ?, ?, ?, ?, ?)",
        shot.frame, shot.run_id, shot.cameras_expected, shot.cameras_ok, shot.missing, shot.skew_ms,
        shot.complete() ? 1 : 0);
  });
}

std::vector<ShotRow> ShotStore::Shots() const {
  Statement st = db_.Prepare(
      "SELECT frame, run_id, cameras_expected, cameras_ok, missing, skew_ms FROM shots "
      "ORDER BY frame");
  std::vector<ShotRow> out;
  while (st.Step()) {
    ShotRow r;
    st.Read(r.frame, r.run_id, r.cameras_expected, r.cameras_ok, r.missing, r.skew_ms);
    out.push_back(r);
  }
  return out;
}

void ShotStore::SetCameraStats(std::int64_t run_id, const CameraStatsRow& c) {
  db_.Execute(
      "INSERT OR REPLACE INTO camera_stats (run_id, camera, serial, shots_ok, failures, "
      "incomplete_buffers, reconnects, resent_packets, missing_packets, max_skew_ms, bytes, "
      "seconds, last_error) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
      run_id, c.camera, c.serial, c.shots_ok, c.failures, c.incomplete_buffers, c.reconnects,
      c.resent_packets, c.missing_packets, c.max_skew_ms, c.bytes, c.seconds, c.last_error);
}

std::vector<CameraStatsRow> ShotStore::CameraStats(std::int64_t run_id) const {
  Statement st = db_.Prepare(
      "SELECT camera, serial, shots_ok, failures, incomplete_buffers, reconnects, "
      "resent_packets, missing_packets, max_skew_ms, bytes, seconds, last_error FROM "
      "camera_stats WHERE run_id = ? ORDER BY camera");
  st.Bind(run_id);
  std::vector<CameraStatsRow> out;
  while (st.Step()) {
    CameraStatsRow c;
    st.Read(c.camera, c.serial, c.shots_ok, c.failures, c.incomplete_buffers, c.reconnects,
            c.resent_packets, c.missing_packets, c.max_skew_ms, c.bytes, c.seconds, c.last_error);
    out.push_back(c);
  }
  return out;
}

}  // namespace tubescope
