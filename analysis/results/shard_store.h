// Shard databases of a record processed on a cluster (docs/cluster.md): every task
// writes its frames into a database of its own under results/shards/ (many writers on one
// SQLite file over a network filesystem are unsafe), with the same tables as
// results/tubescope.db; MergeShards folds them into the record's database.
//
// Merging is idempotent: each (shard, frame) merged is remembered with the shard's time of
// the result (shard_frames, schema v11), so a rerun folds in only what is new. A frame with
// results from two places keeps the newer one (frames.updated_utc; a tie goes to the shard
// merged last, in name order), and says so in the log. A frame that failed in a shard never
// removes a done result: the failure is recorded beside it (frames.retry_failure), as a
// failed `process --force` does. Runs are copied once each (shard_runs), so every merged
// frame still names the task's run: its host, pid, options and software version.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/database/database.h"
#include "core/database/run_store.h"

namespace tubescope {

// Rollback journal, not WAL (a shard may sit on a network filesystem).
Database::Options ShardDatabaseOptions();

// Creates the shard `shard` (its folder too) for a task of the record whose database is
// `main`: the schema, the record's identity (root, rig.yaml checksum) and main's calibrations
// (so a task's frames name the calibration they were measured with). An existing shard is
// left as it is (a requeued task resumes in it).
void CreateShard(Database& main, const std::filesystem::path& shard, const std::string& record_root,
                 const std::string& rig_sha256);

struct ShardMergeSummary {
  int shards = 0;
  int merged = 0;                // done frames copied in (new or newer)
  int failures = 0;              // failed frames recorded (as failed, or beside a kept done result)
  int unchanged = 0;             // (shard, frame) results merged before, not changed since
  int kept_newer = 0;            // the record's database had a newer result: the shard's not taken
  std::vector<std::string> log;  // "frame N: ..." for every replaced or kept-newer result
};

// Folds the shards (in name order, one transaction each) into `main`, each from a snapshot
// (VACUUM INTO a temporary file, under a read lock) so a task still writing its shard is
// never blocked by the merge. `name_of` gives the
// name a shard is remembered under (its path inside results/). Throws Error naming the shard
// when it belongs to another rig.yaml than `rig_sha256` or cannot be read.
ShardMergeSummary MergeShards(Database& main, const std::vector<std::filesystem::path>& shards,
                              const std::vector<std::string>& names, const std::string& rig_sha256);

// A shard's frame states (an absent shard: empty), for `tubescope status`.
std::map<int, FrameStatus> ShardFrameStates(const std::filesystem::path& shard);

// The frames whose results in `main` came from the shard remembered as `name`.
std::set<int> MergedFrames(const Database& main, const std::string& name);

// The tables with per-frame results that a merge copies (also cleared when replaced).
const std::vector<std::string>& ShardFrameTables();

}  // namespace tubescope
