// The result store (analysis/results/result_store.h) on a real SQLite file: a frame's results are
// replaced atomically, failures and --force resets clear them, every moved pair keeps its
// stagger row, and databases written by earlier schema versions migrate with their data.
#include "analysis/results/result_store.h"

#include <gtest/gtest.h>

#include "core/database/run_store.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

std::vector<Measurement> SomeMeasurements(int frame, int n) {
  std::vector<Measurement> out;
  for (int i = 0; i < n; ++i) {
    out.push_back({frame, 100. + i, 203. + 0.01 * i,
                   i % 2 ? Method::kCorrected : Method::kUncorrected, Estimator::kMesh, 0.05});
  }
  return out;
}

FrameRows Result(int frame, std::int64_t run, int measurements) {
  FrameRows r;
  r.frame = frame;
  r.run_id = run;
  r.measurements = SomeMeasurements(frame, measurements);
  return r;
}

TEST(ResultStore, RefusesResultsOfAnUnregisteredFrame) {
  auto db = Database::Open(":memory:");
  EXPECT_THROW(ResultStore(*db).CommitFrame(Result(42, 0, 1)), StoreError);
  EXPECT_TRUE(ResultStore(*db).Measurements().empty());
}

TEST(ResultStore, FrameLifecycle) {
  auto db = Database::Open(":memory:");
  RunStore runs(*db);
  ResultStore store(*db);
  runs.RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
  const auto run = runs.BeginRun({"process", "test", "{}"});
  FrameRows r = Result(0, run, 6);
  r.timings = {{"sgbm", 0.2}};
  store.CommitFrame(r);
  store.MarkFrameFailed(1, run, "cam2: image missing");
  const FrameCounts c = runs.CountFrames();
  EXPECT_EQ(c.done, 1);
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.pending, 1);
  EXPECT_EQ(runs.Frame(1)->reason, "cam2: image missing");
  EXPECT_EQ(store.Timings(run, 0).at(0).stage, "sgbm");
  store.AddTiming(run, std::nullopt, {"load_calibration", 0.05});
  ASSERT_EQ(store.Timings(run, std::nullopt).size(), 1u);
  EXPECT_EQ(store.Timings(run, std::nullopt)[0].stage, "load_calibration");

  // A flagged diameter keeps its flag.
  FrameRows flagged = Result(2, run, 2);
  flagged.measurements[1].flag = "-X laser-line crossing: 3 points, sigma from ±15 mm";
  store.CommitFrame(flagged);
  ASSERT_EQ(store.Measurements(2).size(), 2u);
  EXPECT_EQ(store.Measurements(2)[0].flag, "");
  EXPECT_EQ(store.Measurements(2)[1].flag, flagged.measurements[1].flag);
  store.ResetFrame(2);

  // Committing again replaces the frame's results instead of adding to them.
  store.CommitFrame(Result(0, run, 2));
  EXPECT_EQ(store.Measurements(0).size(), 2u);
  EXPECT_TRUE(store.Timings(run, 0).empty());
  // --force: back to pending with results removed.
  store.ResetFrame(0);
  EXPECT_EQ(runs.Frame(0)->status, FrameStatus::kPending);
  EXPECT_TRUE(store.Measurements(0).empty());
  EXPECT_THROW(store.MarkFrameFailed(99, run, "x"), StoreError);
}

TEST(ResultStore, KeepsEveryPairsStaggerAndTheCalibrationUsed) {
  auto db = Database::Open(":memory:");
  RunStore runs(*db);
  ResultStore store(*db);
  runs.RegisterFrames({{0, 0.}});
  db->Execute(
      "INSERT INTO calibrations (created_utc, yaml_path, inputs_json, quality_json, "
      "verdict, yaml_checksum) VALUES ('t', 'calibration.yaml', '{}', '{}', 'good', 'c')");
  const std::int64_t calibration = db->LastInsertRowId();
  const auto run = runs.BeginRun({"process", "test", "{}"});
  FrameRows r = Result(0, run, 2);
  r.calibration_id = calibration;
  r.stagger = {{"C", "A", -0.5, 0.25, 0.11, 0.09, 10}, {"B", "A", 3.2, -2.4, 0.12, 0.1, 12}};
  r.cylinders = {{Method::kCorrected, {0., -1., 0.}, {1., 2., 3.}, 101.6, 0.2, 12000}};
  r.artifacts = {{"mesh", "meshes/000000.ply", 10, 20}};
  store.CommitFrame(r);
  const std::vector<Stagger> s = store.FrameStagger(0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].pair, "B");
  EXPECT_EQ(s[0].reference_pair, "A");
  EXPECT_EQ(s[0].px_mm, 3.2);
  EXPECT_EQ(s[0].rms_mm, 0.12);
  EXPECT_EQ(s[0].slices, 12);
  EXPECT_EQ(s[1].pair, "C");
  EXPECT_EQ(s[1].pz_mm, 0.25);
  EXPECT_EQ(runs.Frame(0)->calibration_id, calibration);
  EXPECT_EQ(store.Cylinders(0).at(0).origin[2], 3.);
  EXPECT_EQ(store.Artifacts(0).at(0).face_count, 20);
}

TEST(ResultStore, MigratesVersion1DataForward) {
  testing::TempDir dir;
  const auto path = dir / "old.db";
  {
    // What TubeScope with schema v1 wrote.
    auto v1 = Database::Open(path, {.target_version = 1});
    ASSERT_EQ(v1->SchemaVersion(), 1);
    v1->Execute("INSERT INTO frames (frame, timestamp_s) VALUES (0, 0), (1, 60)");
    v1->Execute(
        "INSERT INTO runs (command, software_version, options_json, started_utc) "
        "VALUES ('process', '0.0.1', '{\"jobs\":2}', 't')");
    for (int i = 0; i < 4; ++i) {
      v1->Execute(
          "INSERT INTO measurements (frame, height_mm, diameter_mm, method, estimator) "
          "VALUES (0, ?, 203.1, ?, 'mesh')",
          100. + i, i % 2 ? "corrected" : "uncorrected");
    }
    v1->Execute("UPDATE frames SET status = 'done', run_id = 1 WHERE frame = 0");
  }
  EXPECT_EQ(Database::Inspect(path).schema_version, 1);
  auto db = Database::Open(path);
  EXPECT_EQ(db->SchemaVersion(), Database::LatestSchemaVersion());
  EXPECT_EQ(db->IntegrityCheck(), "ok");
  RunStore runs(*db);
  ResultStore store(*db);
  EXPECT_EQ(store.Measurements(0).size(), 4u);
  EXPECT_EQ(runs.Frame(0)->status, FrameStatus::kDone);
  ASSERT_EQ(runs.Runs().size(), 1u);
  EXPECT_EQ(runs.Runs()[0].info.options_json, "{\"jobs\":2}");
  // The later tables are usable after the migration.
  FrameRows r = Result(1, 1, 2);
  r.artifacts = {{"mesh", "meshes/000001.ply", 10, 20}};
  r.stagger = {{"B", "A", 1.5, -0.5, 0.1, 0.08, 8}};
  store.CommitFrame(r);
  EXPECT_EQ(store.Artifacts(1).at(0).face_count, 20);
  EXPECT_EQ(store.FrameStagger(1).at(0).px_mm, 1.5);
}

TEST(ResultStore, MigratesVersion4StaggerRowsToPerPairRows) {
  testing::TempDir dir;
  const auto path = dir / "v4.db";
  {
    auto v4 = Database::Open(path, {.target_version = 4});
    v4->Execute("INSERT INTO frames (frame, timestamp_s, status) VALUES (3, 180, 'done')");
    // v4 kept one shift per frame; residual_mm was the robust (Huber) cost.
    v4->Execute(
        "INSERT INTO stagger (frame, px_mm, pz_mm, residual_mm, slices) "
        "VALUES (3, 3.1, -2.3, 0.21, 11)");
  }
  auto db = Database::Open(path);
  const std::vector<Stagger> s = ResultStore(*db).FrameStagger(3);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].pair, "");  // not recorded before v5
  EXPECT_EQ(s[0].px_mm, 3.1);
  EXPECT_EQ(s[0].pz_mm, -2.3);
  EXPECT_FALSE(s[0].rms_mm.has_value());
  EXPECT_EQ(s[0].huber_cost_mm, 0.21);
  EXPECT_EQ(s[0].slices, 11);
}

}  // namespace
}  // namespace tubescope
