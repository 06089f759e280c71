#include "core/database/database_schema.h"

namespace tubescope::internal {

const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> migrations = {
      {1, "record, runs, frames, measurements, stage timings", R"SQL(
CREATE TABLE record (
  id            INTEGER PRIMARY KEY CHECK (id = 1),
  root_path     TEXT NOT NULL,
  rig_sha256    TEXT NOT NULL,
  created_utc   TEXT NOT NULL
);
CREATE TABLE runs (
  id               INTEGER PRIMARY KEY,
  command          TEXT NOT NULL,
  software_version TEXT NOT NULL,
  options_json     TEXT NOT NULL DEFAULT '{}',
  started_utc      TEXT NOT NULL,
  finished_utc     TEXT,
  status           TEXT NOT NULL DEFAULT 'running'
                   CHECK (status IN ('running', 'finished', 'failed', 'interrupted')),
  pid              INTEGER NOT NULL DEFAULT 0,
  host             TEXT NOT NULL DEFAULT ''
);
CREATE TABLE frames (
  frame        INTEGER PRIMARY KEY CHECK (frame >= 0),
  timestamp_s  REAL NOT NULL,
  status       TEXT NOT NULL DEFAULT 'pending' CHECK (status IN ('pending', 'done', 'failed')),
  reason       TEXT NOT NULL DEFAULT '',
  run_id       INTEGER REFERENCES runs(id) ON DELETE SET NULL,
  updated_utc  TEXT
);
CREATE INDEX frames_by_status ON frames(status);
CREATE TABLE measurements (
  id               INTEGER PRIMARY KEY,
  frame            INTEGER NOT NULL REFERENCES frames(frame) ON DELETE CASCADE,
  height_mm        REAL NOT NULL,
  diameter_mm      REAL NOT NULL,
  method           TEXT NOT NULL CHECK (method IN ('uncorrected', 'corrected')),
  estimator        TEXT NOT NULL DEFAULT 'mesh' CHECK (estimator IN ('mesh', 'fit')),
  fit_residual_mm  REAL,
  UNIQUE (frame, height_mm, method, estimator)
);
CREATE TABLE stage_timings (
  run_id   INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  frame    INTEGER REFERENCES frames(frame) ON DELETE CASCADE,
  stage    TEXT NOT NULL,
  seconds  REAL NOT NULL
);
CREATE INDEX stage_timings_by_run ON stage_timings(run_id, frame);
)SQL"},
      {2, "calibrations, per-frame clouds/meshes (artifacts) and stagger correction", R"SQL(
CREATE TABLE calibrations (
  id            INTEGER PRIMARY KEY,
  run_id        INTEGER REFERENCES runs(id) ON DELETE SET NULL,
  created_utc   TEXT NOT NULL,
  yaml_path     TEXT NOT NULL,
  inputs_json   TEXT NOT NULL,
  quality_json  TEXT NOT NULL,
  verdict       TEXT NOT NULL CHECK (verdict IN ('good', 'marginal', 'bad'))
);
ALTER TABLE frames ADD COLUMN calibration_id INTEGER REFERENCES calibrations(id);
CREATE TABLE artifacts (
  id           INTEGER PRIMARY KEY,
  frame        INTEGER NOT NULL REFERENCES frames(frame) ON DELETE CASCADE,
  kind         TEXT NOT NULL,
  path         TEXT NOT NULL,
  point_count  INTEGER NOT NULL DEFAULT 0,
  face_count   INTEGER NOT NULL DEFAULT 0,
  UNIQUE (frame, kind)
);
CREATE TABLE stagger (
  frame        INTEGER PRIMARY KEY REFERENCES frames(frame) ON DELETE CASCADE,
  px_mm        REAL NOT NULL,
  pz_mm        REAL NOT NULL,
  residual_mm  REAL,
  slices       INTEGER NOT NULL DEFAULT 0
);
)SQL"},
      {3, "per-frame cylinder fits and specimen frames (corrected and uncorrected)", R"SQL(
CREATE TABLE cylinders (
  frame       INTEGER NOT NULL REFERENCES frames(frame) ON DELETE CASCADE,
  method      TEXT NOT NULL CHECK (method IN ('uncorrected', 'corrected')),
  axis_x REAL NOT NULL, axis_y REAL NOT NULL, axis_z REAL NOT NULL,
  origin_x REAL NOT NULL, origin_y REAL NOT NULL, origin_z REAL NOT NULL,
  radius_mm   REAL NOT NULL,
  rms_mm      REAL NOT NULL,
  points      INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (frame, method)
);
)SQL"},
      {4, "live acquisition: shots (which cameras arrived), per-camera statistics, clock", R"SQL(
CREATE TABLE acquisition_clock (
  id            INTEGER PRIMARY KEY CHECK (id = 1),
  t0_unix_s     REAL NOT NULL,
  t0_utc        TEXT NOT NULL
);
CREATE TABLE shots (
  frame          INTEGER PRIMARY KEY REFERENCES frames(frame) ON DELETE CASCADE,
  run_id         INTEGER REFERENCES runs(id) ON DELETE SET NULL,
  cameras_expected INTEGER NOT NULL,
  cameras_ok     INTEGER NOT NULL,
  missing        TEXT NOT NULL DEFAULT '',
  skew_ms        REAL,
  complete       INTEGER NOT NULL CHECK (complete IN (0, 1))
);
CREATE TABLE camera_stats (
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  camera        TEXT NOT NULL,
  serial        TEXT NOT NULL,
  shots_ok      INTEGER NOT NULL DEFAULT 0,
  failures      INTEGER NOT NULL DEFAULT 0,
  incomplete_buffers INTEGER NOT NULL DEFAULT 0,
  reconnects    INTEGER NOT NULL DEFAULT 0,
  resent_packets INTEGER NOT NULL DEFAULT 0,
  missing_packets INTEGER NOT NULL DEFAULT 0,
  max_skew_ms   REAL NOT NULL DEFAULT 0,
  bytes         INTEGER NOT NULL DEFAULT 0,
  seconds       REAL NOT NULL DEFAULT 0,
  last_error    TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (run_id, camera)
);
)SQL"},
      {5,
       "stagger per (frame, pair) with its reference pair and a true RMS; the checksum of "
       "each calibration's yaml",
       R"SQL(
CREATE TABLE stagger_v5 (
  frame          INTEGER NOT NULL REFERENCES frames(frame) ON DELETE CASCADE,
  pair           TEXT NOT NULL,
  reference_pair TEXT NOT NULL DEFAULT '',
  px_mm          REAL NOT NULL,
  pz_mm          REAL NOT NULL,
  rms_mm         REAL,
  huber_cost_mm  REAL,
  slices         INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (frame, pair)
);
INSERT INTO stagger_v5 (frame, pair, reference_pair, px_mm, pz_mm, rms_mm, huber_cost_mm, slices)
  SELECT frame, '', '', px_mm, pz_mm, NULL, residual_mm, slices FROM stagger;
DROP TABLE stagger;
ALTER TABLE stagger_v5 RENAME TO stagger;
ALTER TABLE calibrations ADD COLUMN yaml_checksum TEXT;
)SQL"},
      {6, "a failed retry of a done frame (--force) is recorded beside its kept result", R"SQL(
ALTER TABLE frames ADD COLUMN retry_failure TEXT NOT NULL DEFAULT '';
ALTER TABLE frames ADD COLUMN retry_failure_run_id INTEGER REFERENCES runs(id) ON DELETE SET NULL;
ALTER TABLE frames ADD COLUMN retry_failure_utc TEXT;
)SQL"},
      {7, "the event log: alarms, failed frames, camera events, operator notes", R"SQL(
CREATE TABLE events (
  id       INTEGER PRIMARY KEY,
  utc      TEXT NOT NULL,
  kind     TEXT NOT NULL CHECK (kind IN ('alarm', 'frame_failed', 'camera', 'note', 'mark')),
  frame    INTEGER,
  pair     TEXT NOT NULL DEFAULT '',
  message  TEXT NOT NULL,
  run_id   INTEGER REFERENCES runs(id) ON DELETE SET NULL
);
CREATE INDEX events_by_frame ON events(frame);
)SQL"},
      {8, "uncertainty: each diameter's sigma and its budget, each shift's and radius's sigma",
       R"SQL(
ALTER TABLE measurements ADD COLUMN sigma_mm REAL;
ALTER TABLE measurements ADD COLUMN sigma_calibration_mm REAL;
ALTER TABLE measurements ADD COLUMN sigma_matching_mm REAL;
ALTER TABLE measurements ADD COLUMN sigma_stagger_mm REAL;
ALTER TABLE measurements ADD COLUMN sigma_fit_mm REAL;
ALTER TABLE stagger ADD COLUMN sigma_px_mm REAL;
ALTER TABLE stagger ADD COLUMN sigma_pz_mm REAL;
ALTER TABLE cylinders ADD COLUMN radius_sigma_mm REAL;
)SQL"},
      {9, "the loading frame's log: its source, columns, units, clock offset, samples",
       R"SQL(
CREATE TABLE load_history (
  id                   INTEGER PRIMARY KEY CHECK (id = 1),
  source               TEXT NOT NULL,
  layout               TEXT NOT NULL,
  title                TEXT NOT NULL DEFAULT '',
  time_column          TEXT NOT NULL,
  displacement_column  TEXT NOT NULL,
  load_column          TEXT NOT NULL DEFAULT '',
  cycle_column         TEXT NOT NULL DEFAULT '',
  time_unit            TEXT NOT NULL DEFAULT '',
  displacement_unit    TEXT NOT NULL DEFAULT '',
  load_unit            TEXT NOT NULL DEFAULT '',
  offset_s             REAL NOT NULL,
  sync                 TEXT NOT NULL CHECK (sync IN ('offset', 'auto')),
  sync_note            TEXT NOT NULL DEFAULT '',
  imported_utc         TEXT NOT NULL,
  run_id               INTEGER REFERENCES runs(id) ON DELETE SET NULL
);
CREATE TABLE load_samples (
  i                INTEGER PRIMARY KEY,
  time_s           REAL NOT NULL,
  displacement_mm  REAL NOT NULL,
  load_kn          REAL,
  cycle            INTEGER
);
)SQL"},
      {10, "every stagger estimate per frame and pair by method (geometric, learned)",
       R"SQL(
CREATE TABLE stagger_estimates (
  frame    INTEGER NOT NULL REFERENCES frames(frame) ON DELETE CASCADE,
  pair     TEXT NOT NULL,
  method   TEXT NOT NULL CHECK (method IN ('geometric', 'learned')),
  px_mm    REAL NOT NULL,
  pz_mm    REAL NOT NULL,
  seconds  REAL NOT NULL DEFAULT 0,
  PRIMARY KEY (frame, pair, method)
);
)SQL"},
      {11, "cluster shards folded in by `tubescope merge`: their runs and frames",
       R"SQL(
CREATE TABLE shard_runs (
  shard         TEXT NOT NULL,
  shard_run_id  INTEGER NOT NULL,
  run_id        INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  PRIMARY KEY (shard, shard_run_id)
);
CREATE TABLE shard_frames (
  shard              TEXT NOT NULL,
  frame              INTEGER NOT NULL REFERENCES frames(frame) ON DELETE CASCADE,
  shard_updated_utc  TEXT NOT NULL,
  outcome            TEXT NOT NULL
                     CHECK (outcome IN ('merged', 'failed', 'retry_failure', 'kept_newer')),
  merged_utc         TEXT NOT NULL,
  PRIMARY KEY (shard, frame)
);
)SQL"},
      {12, "why a diameter or its sigma rests on weak geometry (empty: sound)", R"SQL(
ALTER TABLE measurements ADD COLUMN flag TEXT NOT NULL DEFAULT '';
)SQL"},
      {13, "displacement and strain fields: one row per frame and per camera, the field files",
       R"SQL(
CREATE TABLE field_frames (
  frame            INTEGER PRIMARY KEY REFERENCES frames(frame) ON DELETE CASCADE,
  reference_frame  INTEGER NOT NULL,
  run_id           INTEGER REFERENCES runs(id) ON DELETE SET NULL,
  frame_run_id     INTEGER,
  signature        TEXT NOT NULL,
  path             TEXT NOT NULL,
  points           INTEGER NOT NULL,
  followed         INTEGER NOT NULL,
  with_strain      INTEGER NOT NULL,
  peak_e_hoop      REAL,
  peak_height_mm   REAL,
  peak_angle_deg   REAL,
  seconds          REAL NOT NULL DEFAULT 0,
  updated_utc      TEXT NOT NULL
);
CREATE TABLE field_cameras (
  frame        INTEGER NOT NULL REFERENCES field_frames(frame) ON DELETE CASCADE,
  camera       TEXT NOT NULL,
  tracked      INTEGER NOT NULL,
  lost         INTEGER NOT NULL,
  median_zncc  REAL NOT NULL,
  PRIMARY KEY (frame, camera)
);
)SQL"},
      {14, "the fields' reference updates: per frame how many, per camera its reference",
       R"SQL(
ALTER TABLE field_frames ADD COLUMN reference_updates INTEGER NOT NULL DEFAULT 0;
ALTER TABLE field_frames ADD COLUMN reanchors INTEGER NOT NULL DEFAULT 0;
ALTER TABLE field_cameras ADD COLUMN reference_frame INTEGER;
)SQL"},
      {15, "a strain gauge logger's export: its source, clock offset, channels and samples",
       R"SQL(
CREATE TABLE gauge_log (
  id            INTEGER PRIMARY KEY CHECK (id = 1),
  source        TEXT NOT NULL,
  layout        TEXT NOT NULL,
  title         TEXT NOT NULL DEFAULT '',
  time_column   TEXT NOT NULL,
  time_unit     TEXT NOT NULL DEFAULT '',
  offset_s      REAL NOT NULL,
  sync          TEXT NOT NULL CHECK (sync IN ('offset', 'auto')),
  sync_note     TEXT NOT NULL DEFAULT '',
  imported_utc  TEXT NOT NULL
);
CREATE TABLE gauge_channels (
  channel  INTEGER PRIMARY KEY,
  name     TEXT NOT NULL,
  unit     TEXT NOT NULL DEFAULT ''
);
CREATE TABLE gauge_samples (
  i       INTEGER PRIMARY KEY,
  time_s  REAL NOT NULL
);
CREATE TABLE gauge_values (
  channel  INTEGER NOT NULL REFERENCES gauge_channels(channel) ON DELETE CASCADE,
  i        INTEGER NOT NULL REFERENCES gauge_samples(i) ON DELETE CASCADE,
  strain   REAL,
  PRIMARY KEY (channel, i)
);
)SQL"},
  };
  return migrations;
}

}  // namespace tubescope::internal
