#include "analysis/results/shard_store.h"

#include <algorithm>
#include <optional>

#include <fmt/core.h>

#include "core/util/error.h"
#include "core/util/temp_file.h"

namespace tubescope {
namespace fs = std::filesystem;

namespace {

// The shard, attached to the main connection as `shard` for as long as this lives.
class Attached {
 public:
  Attached(Database& main, const fs::path& shard) : main_(main) {
    main_.Execute("ATTACH DATABASE ? AS shard", shard.string());
  }
  ~Attached() {
    try {
      main_.Execute("DETACH DATABASE shard");
    } catch (...) {  // a failed detach leaves the connection usable; nothing more to do
    }
  }
  Attached(const Attached&) = delete;
  Attached& operator=(const Attached&) = delete;

 private:
  Database& main_;
};

std::vector<std::string> Columns(const Database& db, const std::string& table) {
  Statement st = db.Prepare("SELECT name FROM pragma_table_info(?, 'main') ORDER BY cid");
  st.Bind(table);
  std::vector<std::string> names;
  while (st.Step()) names.push_back(st.Text(0));
  return names;
}

std::string Join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : sep) + p;
  return out;
}

// A shard's frame row with its run and calibration already mapped into main's ids.
struct ShardFrame {
  int frame = 0;
  double timestamp_s = 0.;
  std::string status, reason, updated_utc, retry_failure;
  std::optional<std::int64_t> run_id, calibration_id, retry_run_id;
  std::optional<std::string> retry_utc;
};

std::vector<ShardFrame> ShardFrames(const Database& db) {
  Statement st = db.Prepare(
      "SELECT f.frame, f.timestamp_s, f.status, f.reason, COALESCE(f.updated_utc, ''), "
      "f.retry_failure, f.retry_failure_utc, "
      "(SELECT run_id FROM main.shard_runs r, temp.merge_shard n "
      " WHERE r.shard = n.name AND r.shard_run_id = f.run_id), "
      "(SELECT run_id FROM main.shard_runs r, temp.merge_shard n "
      " WHERE r.shard = n.name AND r.shard_run_id = f.retry_failure_run_id), "
      "(SELECT m.id FROM main.calibrations m, shard.calibrations s "
      " WHERE s.id = f.calibration_id AND m.yaml_checksum = s.yaml_checksum "
      " ORDER BY m.id DESC LIMIT 1) "
      "FROM shard.frames f WHERE f.status IN ('done', 'failed') ORDER BY f.frame");
  std::vector<ShardFrame> frames;
  while (st.Step()) {
    ShardFrame f;
    st.Read(f.frame, f.timestamp_s, f.status, f.reason, f.updated_utc, f.retry_failure, f.retry_utc,
            f.run_id, f.retry_run_id, f.calibration_id);
    frames.push_back(std::move(f));
  }
  return frames;
}

// Every run of the shard as a run of main (copied the first time, its state updated after).
void MapRuns(Database& db, const std::string& name) {
  Statement runs = db.Prepare(
      "SELECT id, command, software_version, options_json, started_utc, finished_utc, status, "
      "pid, host FROM shard.runs ORDER BY id");
  while (runs.Step()) {
    std::int64_t id = 0;
    int pid = 0;
    std::string command, version, options, started, status, host;
    std::optional<std::string> finished;
    runs.Read(id, command, version, options, started, finished, status, pid, host);
    Statement known =
        db.Prepare("SELECT run_id FROM main.shard_runs WHERE shard = ? AND shard_run_id = ?");
    known.Bind(name, id);
    if (known.Step()) {
      db.Execute("UPDATE main.runs SET finished_utc = ?, status = ? WHERE id = ?", finished, status,
                 known.Int(0));
      continue;
    }
    db.Execute(
        "INSERT INTO main.runs (command, software_version, options_json, started_utc, "
        "finished_utc, status, pid, host) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        command + " (" + name + ")", version, options, started, finished, status, pid, host);
    db.Execute("INSERT INTO main.shard_runs (shard, shard_run_id, run_id) VALUES (?, ?, ?)", name,
               id, db.LastInsertRowId());
  }
}

void ClearFrame(Database& db, int frame) {
  for (const std::string& table : ShardFrameTables()) {
    db.Execute(("DELETE FROM main." + table + " WHERE frame = ?").c_str(), frame);
  }
}

// For every result table, the statement that copies a frame's rows from the shard: run ids
// mapped, row ids left to main. Built once per shard from main's schema.
std::vector<std::string> CopyStatements(const Database& db) {
  std::vector<std::string> statements;
  for (const std::string& table : ShardFrameTables()) {
    std::vector<std::string> columns = Columns(db, table);
    columns.erase(std::remove(columns.begin(), columns.end(), "id"), columns.end());
    std::vector<std::string> values;
    for (const std::string& c : columns) {
      values.push_back(c != "run_id" ? "s." + c
                                     : "(SELECT r.run_id FROM main.shard_runs r, temp.merge_shard "
                                       "n WHERE r.shard = n.name AND r.shard_run_id = s.run_id)");
    }
    statements.push_back("INSERT INTO main." + table + " (" + Join(columns, ", ") + ") SELECT " +
                         Join(values, ", ") + " FROM shard." + table + " s WHERE s.frame = ?");
  }
  return statements;
}

void CopyFrame(Database& db, const std::vector<std::string>& copy, int frame) {
  for (const std::string& sql : copy) db.Execute(sql.c_str(), frame);
}

struct MainFrame {
  std::string status, updated_utc;
  std::optional<std::string> from_shard;  // the shard its result was merged from
};

std::optional<MainFrame> MainFrameRow(const Database& db, int frame) {
  Statement st = db.Prepare(
      "SELECT status, COALESCE(updated_utc, ''), (SELECT shard FROM main.shard_frames s "
      " WHERE s.frame = f.frame AND s.outcome = 'merged' ORDER BY s.merged_utc DESC, s.rowid "
      " DESC LIMIT 1) FROM main.frames f WHERE frame = ?");
  st.Bind(frame);
  if (!st.Step()) return std::nullopt;
  MainFrame m;
  st.Read(m.status, m.updated_utc, m.from_shard);
  return m;
}

std::string Origin(const MainFrame& m) {
  return m.from_shard ? "shard " + *m.from_shard : "the record's database";
}

std::string KeptNewer(const MainFrame& m, const std::string& name, const ShardFrame& f,
                      ShardMergeSummary& summary) {
  ++summary.kept_newer;
  summary.log.push_back(
      fmt::format("frame {}: kept the newer {} result of {} ({}) over {}'s {} ({})", f.frame,
                  m.status, Origin(m), m.updated_utc, name, f.status, f.updated_utc));
  return "kept_newer";
}

// A failure beside main's done result, which stays.
std::string RetryFailure(Database& db, const MainFrame& m, const std::string& name,
                         const ShardFrame& f, ShardMergeSummary& summary) {
  db.Execute(
      "UPDATE main.frames SET retry_failure = ?, retry_failure_run_id = ?, retry_failure_utc = ? "
      "WHERE frame = ?",
      f.reason, f.run_id, f.updated_utc, f.frame);
  ++summary.failures;
  summary.log.push_back(fmt::format("frame {}: failed in {} ({}); the done result of {} is kept",
                                    f.frame, name, f.reason, Origin(m)));
  return "retry_failure";
}

// The shard's state and results in place of main's.
std::string Take(Database& db, const std::vector<std::string>& copy, const MainFrame& m,
                 const std::string& name, const ShardFrame& f, ShardMergeSummary& summary) {
  if (m.status == "done") {
    summary.log.push_back(fmt::format("frame {}: {}'s result ({}) replaces that of {} ({})",
                                      f.frame, name, f.updated_utc, Origin(m), m.updated_utc));
  }
  ClearFrame(db, f.frame);
  if (f.status == "done") CopyFrame(db, copy, f.frame);
  db.Execute(
      "UPDATE main.frames SET status = ?, reason = ?, run_id = ?, calibration_id = ?, "
      "updated_utc = ?, retry_failure = ?, retry_failure_run_id = ?, retry_failure_utc = ? "
      "WHERE frame = ?",
      f.status, f.reason, f.run_id, f.calibration_id, f.updated_utc, f.retry_failure,
      f.retry_run_id, f.retry_utc, f.frame);
  ++(f.status == "done" ? summary.merged : summary.failures);
  return f.status == "done" ? "merged" : "failed";
}

// One shard frame into main; returns the outcome remembered in shard_frames. Done beats
// failed whatever their times (a failure never removes a result); between two results of the
// same kind the newer wins.
std::string MergeFrame(Database& db, const std::vector<std::string>& copy, const std::string& name,
                       const ShardFrame& f, ShardMergeSummary& summary) {
  db.Execute("INSERT OR IGNORE INTO main.frames (frame, timestamp_s) VALUES (?, ?)", f.frame,
             f.timestamp_s);
  const MainFrame m = *MainFrameRow(db, f.frame);
  const bool main_newer = m.updated_utc > f.updated_utc;
  if (f.status == "done") {
    if (m.status == "done" && main_newer) return KeptNewer(m, name, f, summary);
    return Take(db, copy, m, name, f, summary);
  }
  if (m.status == "done") {
    return main_newer ? KeptNewer(m, name, f, summary) : RetryFailure(db, m, name, f, summary);
  }
  if (m.status == "failed" && main_newer) return KeptNewer(m, name, f, summary);
  return Take(db, copy, m, name, f, summary);
}

bool AlreadyMerged(const Database& db, const std::string& name, const ShardFrame& f) {
  Statement st = db.Prepare(
      "SELECT 1 FROM main.shard_frames WHERE shard = ? AND frame = ? AND shard_updated_utc = ?");
  st.Bind(name, f.frame, f.updated_utc);
  return st.Step();
}

void CheckRig(const Database& db, const fs::path& shard, const std::string& rig_sha256) {
  Statement st = db.Prepare("SELECT rig_sha256 FROM shard.record WHERE id = 1");
  if (st.Step() && st.Text(0) == rig_sha256) return;
  throw Error(shard.string() +
              ": this shard was made for another rig.yaml (or not by a cluster task of this "
              "record); move it out of results/shards/ and merge again");
}

// A consistent copy of the shard (VACUUM INTO, under a read lock only), so that the merge's
// write transaction never locks a shard that a running task still writes.
class Snapshot {
 public:
  Snapshot(Database& db, const fs::path& shard) : file_("tubescope-merge") {
    Attached attached(db, shard);
    db.Execute("VACUUM shard INTO ?", file_.path().string());
  }
  const fs::path& path() const { return file_.path(); }

 private:
  TempFile file_;  // created empty, which VACUUM INTO accepts
};

void MergeShard(Database& db, const fs::path& shard, const std::string& name,
                const std::string& rig_sha256, ShardMergeSummary& summary) {
  Database::Open(shard, ShardDatabaseOptions());  // migrated to this build's schema
  const Snapshot snapshot(db, shard);
  Attached attached(db, snapshot.path());
  CheckRig(db, shard, rig_sha256);
  db.Transaction([&] {
    db.Execute("CREATE TEMP TABLE IF NOT EXISTS merge_shard (name TEXT NOT NULL)");
    db.Execute("DELETE FROM temp.merge_shard");
    db.Execute("INSERT INTO temp.merge_shard (name) VALUES (?)", name);
    MapRuns(db, name);
    const std::vector<std::string> copy = CopyStatements(db);
    for (const ShardFrame& f : ShardFrames(db)) {
      if (AlreadyMerged(db, name, f)) {
        ++summary.unchanged;
        continue;
      }
      const std::string outcome = MergeFrame(db, copy, name, f, summary);
      db.Execute(
          "INSERT OR REPLACE INTO main.shard_frames (shard, frame, shard_updated_utc, outcome, "
          "merged_utc) VALUES (?, ?, ?, ?, ?)",
          name, f.frame, f.updated_utc, outcome, NowUtc());
    }
  });
  ++summary.shards;
}

}  // namespace

Database::Options ShardDatabaseOptions() {
  Database::Options o;
  o.wal = false;
  return o;
}

const std::vector<std::string>& ShardFrameTables() {
  static const std::vector<std::string> tables = {"measurements", "stage_timings",     "artifacts",
                                                  "stagger",      "stagger_estimates", "cylinders"};
  return tables;
}

void CreateShard(Database& main, const fs::path& shard, const std::string& record_root,
                 const std::string& rig_sha256) {
  std::error_code ec;
  if (fs::exists(shard, ec)) return;
  fs::create_directories(shard.parent_path(), ec);
  if (ec) throw Error(shard.parent_path().string() + ": cannot create the folder: " + ec.message());
  const fs::path partial = shard.string() + ".partial";
  fs::remove(partial, ec);
  {
    auto db = Database::Open(partial, ShardDatabaseOptions());
    RunStore(*db).SetRecord(record_root, rig_sha256);
  }
  {
    Attached attached(main, partial);
    std::vector<std::string> columns = Columns(main, "calibrations");
    std::vector<std::string> values;
    for (const std::string& c : columns) values.push_back(c == "run_id" ? "NULL" : c);
    main.Execute(("INSERT INTO shard.calibrations (" + Join(columns, ", ") + ") SELECT " +
                  Join(values, ", ") + " FROM main.calibrations")
                     .c_str());
  }
  fs::rename(partial, shard, ec);
  if (ec) throw Error(shard.string() + ": cannot create the shard: " + ec.message());
}

ShardMergeSummary MergeShards(Database& main, const std::vector<fs::path>& shards,
                              const std::vector<std::string>& names,
                              const std::string& rig_sha256) {
  ShardMergeSummary summary;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    MergeShard(main, shards[i], names.at(i), rig_sha256, summary);
  }
  return summary;
}

std::set<int> MergedFrames(const Database& main, const std::string& name) {
  Statement st =
      main.Prepare("SELECT frame FROM shard_frames WHERE shard = ? AND outcome = 'merged'");
  st.Bind(name);
  std::set<int> frames;
  while (st.Step()) frames.insert(static_cast<int>(st.Int(0)));
  return frames;
}

std::map<int, FrameStatus> ShardFrameStates(const fs::path& shard) {
  std::map<int, FrameStatus> states;
  std::error_code ec;
  if (!fs::exists(shard, ec)) return states;
  auto db = Database::Open(shard, ShardDatabaseOptions());
  for (const FrameRow& f : RunStore(*db).Frames()) states[f.frame] = f.status;
  return states;
}

}  // namespace tubescope
