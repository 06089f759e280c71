// Shard databases and their merge (analysis/results/shard_store.h) on real SQLite files:
// results copied with every table and the task's run, a rerun merging nothing, the newer of
// two results winning (and logged), a failure never removing a done result, a shard of
// another rig refused, and every per-frame table of the schema either merged or named as not
// processing's (so a table added later cannot be forgotten by the merge).
#include "analysis/results/shard_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

FrameRows Result(int frame, std::int64_t run, double diameter) {
  FrameRows r;
  r.frame = frame;
  r.run_id = run;
  r.measurements = {{frame, 300., diameter, Method::kCorrected, Estimator::kMesh, 0.05},
                    {frame, 300., diameter + 1., Method::kUncorrected, Estimator::kMesh, 0.07}};
  r.stagger = {{"B", "A", 1.25, -0.5, 0.02, 0.01, 12}};
  r.stagger_estimates = {{"B", "geometric", 1.25, -0.5, 0.003}};
  r.artifacts = {{"mesh", "meshes/00000" + std::to_string(frame) + ".ply", 10, 20}};
  r.timings = {{"frame_total", 0.5}};
  CylinderRow c;
  c.radius_mm = diameter / 2.;
  r.cylinders = {c};
  return r;
}

class ShardStore : public ::testing::Test {
 protected:
  ShardStore() : main_(Database::Open(dir_ / "tubescope.db")) {
    RunStore(*main_).RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
  }
  // A shard with these frames done (diameter per frame) by one run, at time `utc`.
  fs::path Shard(const std::string& name, const std::map<int, double>& done, const std::string& utc,
                 const std::string& rig = "rig-sha") {
    const fs::path file = dir_ / "shards" / name;
    CreateShard(*main_, file, "/rec", rig);
    auto db = Database::Open(file, ShardDatabaseOptions());
    RunStore runs(*db);
    runs.RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
    const auto run = runs.BeginRun({"process", "test", "{}"});
    for (const auto& [frame, d] : done) {
      if (d > 0) {
        ResultStore(*db).CommitFrame(Result(frame, run, d));
      } else {
        ResultStore(*db).MarkFrameFailed(frame, run, "camera L: cannot read frame");
      }
    }
    db->Execute("UPDATE frames SET updated_utc = ? WHERE status != 'pending'", utc);
    runs.FinishRun(run, RunStatus::kFinished);
    return file;
  }
  ShardMergeSummary Merge(const std::vector<std::string>& names) {
    std::vector<fs::path> files;
    std::vector<std::string> keys;
    for (const std::string& n : names) {
      files.push_back(dir_ / "shards" / n);
      keys.push_back("shards/" + n);
    }
    return MergeShards(*main_, files, keys, "rig-sha");
  }
  double Diameter(int frame) {
    for (const Measurement& m : ResultStore(*main_).Measurements(frame)) {
      if (m.method == Method::kCorrected) return m.diameter_mm;
    }
    return 0.;
  }
  testing::TempDir dir_;
  std::unique_ptr<Database> main_;
};

TEST_F(ShardStore, MergesEveryTableOnceAndKeepsTheTasksRun) {
  Shard("a.db", {{0, 203.1}, {1, 203.2}}, "2026-12-19T10:00:00Z");
  const ShardMergeSummary m = Merge({"a.db"});
  EXPECT_EQ(m.merged, 2);
  EXPECT_EQ(RunStore(*main_).CountFrames().done, 2);
  EXPECT_DOUBLE_EQ(Diameter(1), 203.2);
  ResultStore results(*main_);
  EXPECT_EQ(results.Measurements(0).size(), 2u);
  ASSERT_EQ(results.FrameStagger(0).size(), 1u);
  EXPECT_EQ(results.FrameStagger(0)[0].px_mm, 1.25);
  EXPECT_EQ(results.Artifacts(1).at(0).path, "meshes/000001.ply");
  EXPECT_EQ(results.Cylinders(1).size(), 1u);
  EXPECT_EQ(results.StaggerEstimates().size(), 2u);
  const auto frame = RunStore(*main_).Frame(1);
  ASSERT_TRUE(frame && frame->run_id);
  const auto run = RunStore(*main_).Run(*frame->run_id);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->info.command, "process (shards/a.db)");
  EXPECT_EQ(results.Timings(*frame->run_id, 1).size(), 1u);

  const ShardMergeSummary again = Merge({"a.db"});
  EXPECT_EQ(again.merged, 0);
  EXPECT_EQ(again.unchanged, 2);
  EXPECT_TRUE(again.log.empty());
  EXPECT_EQ(results.Measurements(0).size(), 2u);
  EXPECT_EQ(RunStore(*main_).Runs().size(), 1u) << "the task's run is copied once";
}

TEST_F(ShardStore, TheNewerOfTwoResultsWinsWhicheverIsMergedFirst) {
  Shard("a.db", {{1, 203.1}}, "2026-12-19T11:00:00Z");  // newer
  Shard("b.db", {{1, 205.5}}, "2026-12-19T10:00:00Z");
  const ShardMergeSummary m = Merge({"a.db", "b.db"});
  EXPECT_DOUBLE_EQ(Diameter(1), 203.1);
  EXPECT_EQ(m.kept_newer, 1);
  ASSERT_EQ(m.log.size(), 1u);
  EXPECT_NE(m.log[0].find("frame 1: kept the newer done result of shard shards/a.db"),
            std::string::npos)
      << m.log[0];
  Shard("c.db", {{1, 204.4}}, "2026-12-19T12:00:00Z");  // newer still
  const ShardMergeSummary c = Merge({"a.db", "b.db", "c.db"});
  EXPECT_DOUBLE_EQ(Diameter(1), 204.4);
  EXPECT_EQ(c.unchanged, 2);
  ASSERT_EQ(c.log.size(), 1u);
  EXPECT_NE(c.log[0].find("replaces that of shard shards/a.db"), std::string::npos) << c.log[0];
  EXPECT_EQ(ResultStore(*main_).Measurements(1).size(), 2u) << "the replaced rows are gone";
}

TEST_F(ShardStore, AFailureNeverRemovesADoneResult) {
  Shard("a.db", {{0, 203.1}}, "2026-12-19T10:00:00Z");
  Shard("b.db", {{0, -1.}, {2, -1.}}, "2026-12-19T11:00:00Z");  // both failed, later
  const ShardMergeSummary m = Merge({"a.db", "b.db"});
  EXPECT_EQ(m.failures, 2);
  const auto f0 = RunStore(*main_).Frame(0), f2 = RunStore(*main_).Frame(2);
  EXPECT_EQ(f0->status, FrameStatus::kDone);
  EXPECT_DOUBLE_EQ(Diameter(0), 203.1);
  EXPECT_EQ(f0->retry_failure, "camera L: cannot read frame");
  EXPECT_EQ(f2->status, FrameStatus::kFailed);
  EXPECT_EQ(f2->reason, "camera L: cannot read frame");
  // A later done result of the failed frame takes its place.
  Shard("c.db", {{2, 203.3}}, "2026-12-19T09:00:00Z");
  Merge({"a.db", "b.db", "c.db"});
  EXPECT_EQ(RunStore(*main_).Frame(2)->status, FrameStatus::kDone);
  EXPECT_DOUBLE_EQ(Diameter(2), 203.3);
}

TEST_F(ShardStore, RefusesAShardOfAnotherRig) {
  Shard("a.db", {{0, 203.1}}, "2026-12-19T10:00:00Z", "another-rig");
  try {
    Merge({"a.db"});
    FAIL() << "merged a shard of another rig";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a.db: this shard was made for another rig.yaml"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(RunStore(*main_).CountFrames().done, 0);
}

TEST_F(ShardStore, EveryPerFrameTableIsMergedOrIsNotProcessings) {
  // Tables with a frame column that processing does not write: its frame state (merged by
  // itself), the live path's shots and events, the merge's own bookkeeping, and the fields,
  // which a cluster task does not make (the merge job makes them over the merged frames).
  const std::set<std::string> not_results = {"frames",       "shots",        "events",
                                             "shard_frames", "field_frames", "field_cameras"};
  Statement st = main_->Prepare(
      "SELECT m.name FROM sqlite_master m, pragma_table_info(m.name) p "
      "WHERE m.type = 'table' AND p.name = 'frame' ORDER BY m.name");
  const auto& merged = ShardFrameTables();
  int tables = 0;
  while (st.Step()) {
    ++tables;
    const std::string table = st.Text(0);
    const bool listed = std::find(merged.begin(), merged.end(), table) != merged.end();
    EXPECT_TRUE(listed || not_results.count(table))
        << table << " has per-frame rows the merge does not copy (ShardFrameTables)";
  }
  EXPECT_EQ(tables, static_cast<int>(merged.size() + not_results.size()));
}

}  // namespace
}  // namespace tubescope
