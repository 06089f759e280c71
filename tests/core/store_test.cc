#include "core/store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "core/error.h"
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

// Raw SQL on a database file, for checks the Store interface deliberately does not offer.
std::string QueryOne(const std::filesystem::path& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out = t ? reinterpret_cast<const char*>(t) : "";
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(Store, CreatesLatestSchemaWithWalAndForeignKeys) {
  testing::TempDir dir;
  auto store = Store::Open(dir / "t.db");
  EXPECT_EQ(store->SchemaVersion(), Store::LatestSchemaVersion());
  EXPECT_EQ(store->IntegrityCheck(), "ok");
  EXPECT_EQ(QueryOne(dir / "t.db", "PRAGMA journal_mode"), "wal");
  // Foreign keys: a measurement of an unregistered frame is refused.
  FrameResult orphan{42, 0, SomeMeasurements(42, 1), {}, {}, {}};
  EXPECT_THROW(store->CommitFrame(orphan), StoreError);
}

TEST(Store, WorksInMemory) {
  auto store = Store::Open(":memory:");
  store->RegisterFrames({{0, 0.}, {1, 60.}});
  EXPECT_EQ(store->CountFrames().pending, 2);
}

TEST(Store, MigratesForwardKeepingData) {
  testing::TempDir dir;
  const auto path = dir / "old.db";
  {
    auto v1 = Store::Open(path, {.target_version = 1});
    ASSERT_EQ(v1->SchemaVersion(), 1);
    v1->RegisterFrames({{0, 0.}, {1, 60.}});
    const auto run = v1->BeginRun({"process", "0.0.1", "{\"jobs\":2}"});
    v1->CommitFrame({0, run, SomeMeasurements(0, 4), {}, {}, {{"stereo", 0.5}}});
    v1->FinishRun(run, RunStatus::kFinished);
  }
  StoreStatus status = Store::Inspect(path);
  EXPECT_EQ(status.schema_version, 1);
  EXPECT_EQ(status.frames.done, 1);
  EXPECT_EQ(status.calibrations, 0);

  auto store = Store::Open(path);
  EXPECT_EQ(store->SchemaVersion(), Store::LatestSchemaVersion());
  EXPECT_EQ(store->IntegrityCheck(), "ok");
  EXPECT_EQ(store->Measurements(0).size(), 4u);
  EXPECT_EQ(store->Frame(0)->status, FrameStatus::kDone);
  ASSERT_EQ(store->Runs().size(), 1u);
  EXPECT_EQ(store->Runs()[0].info.options_json, "{\"jobs\":2}");
  // v2 tables are usable after the migration.
  store->AddCalibration({0, std::nullopt, "", "calibration.yaml", "{}", "{}", Verdict::kMarginal});
  EXPECT_EQ(store->LatestCalibration()->verdict, Verdict::kMarginal);
  store->CommitFrame({1,
                      1,
                      SomeMeasurements(1, 2),
                      {{"mesh", "meshes/000001.ply", 10, 20}},
                      Stagger{1.5, -0.5, 0.1, 8},
                      {}});
  EXPECT_EQ(store->Artifacts(1).at(0).face_count, 20);
  EXPECT_DOUBLE_EQ(store->FrameStagger(1)->px_mm, 1.5);
}

TEST(Store, RefusesANewerSchema) {
  testing::TempDir dir;
  { Store::Open(dir / "new.db"); }
  sqlite3* db = nullptr;
  sqlite3_open((dir / "new.db").c_str(), &db);
  sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  try {
    Store::Open(dir / "new.db");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("new.db"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos);
  }
}

TEST(Store, ErrorsNameTheDatabase) {
  testing::TempDir dir;
  try {
    Store::Open(dir / "no" / "such" / "folder" / "x.db");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("x.db"), std::string::npos) << e.what();
  }
}

TEST(Store, FrameLifecycle) {
  auto store = Store::Open(":memory:");
  store->RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
  const auto run = store->BeginRun({"process", "test", "{}"});
  store->CommitFrame({0, run, SomeMeasurements(0, 6), {}, {}, {{"sgbm", 0.2}}});
  store->MarkFrameFailed(1, run, "cam2: image missing");
  FrameCounts c = store->CountFrames();
  EXPECT_EQ(c.done, 1);
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.pending, 1);
  EXPECT_EQ(store->Frame(1)->reason, "cam2: image missing");
  EXPECT_EQ(store->FramesWithStatus(FrameStatus::kPending), std::vector<int>{2});
  EXPECT_EQ(store->Timings(run, 0).at(0).stage, "sgbm");

  // Committing again replaces the frame's results instead of adding to them.
  store->CommitFrame({0, run, SomeMeasurements(0, 2), {}, {}, {}});
  EXPECT_EQ(store->Measurements(0).size(), 2u);
  // Re-registering keeps status.
  store->RegisterFrames({{0, 0.}, {3, 180.}});
  EXPECT_EQ(store->Frame(0)->status, FrameStatus::kDone);
  EXPECT_EQ(store->CountFrames().total(), 4);
  // --force: back to pending with results removed.
  store->ResetFrame(0);
  EXPECT_EQ(store->Frame(0)->status, FrameStatus::kPending);
  EXPECT_TRUE(store->Measurements(0).empty());
  EXPECT_THROW(store->MarkFrameFailed(99, run, "x"), StoreError);
}

TEST(Store, MarksRunsOfDeadProcessesInterrupted) {
  testing::TempDir dir;
  const auto path = dir / "runs.db";
  {
    auto store = Store::Open(path);
    store->BeginRun({"process", "test", "{}"});
  }
  // Pretend the run belonged to a process that has died.
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db, "UPDATE runs SET pid = 2147483646", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  auto store = Store::Open(path);
  const auto second = store->BeginRun({"process", "test", "{}"});
  auto runs = store->Runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].status, RunStatus::kInterrupted);
  EXPECT_EQ(runs[1].status, RunStatus::kRunning);
  store->FinishRun(second, RunStatus::kFinished);
  EXPECT_EQ(store->Runs()[1].status, RunStatus::kFinished);
  EXPECT_FALSE(store->Runs()[1].finished_utc.empty());
}

}  // namespace
}  // namespace tubescope
