// The database layer (core/database/database.h) and the core store of runs and frames
// (core/database/run_store.h): schema, WAL, foreign keys, migrations, the row-mapping helper,
// nested transactions, runs of dead processes, frame states. The results of frames are tested with
// their store in tests/analysis/results/result_store_test.cc.
#include "core/database/database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "core/database/event_store.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

// Raw SQL on a database file, for checks the stores deliberately do not offer.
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

TEST(Database, CreatesLatestSchemaWithWalAndForeignKeys) {
  testing::TempDir dir;
  auto db = Database::Open(dir / "t.db");
  EXPECT_EQ(db->SchemaVersion(), Database::LatestSchemaVersion());
  EXPECT_EQ(db->IntegrityCheck(), "ok");
  EXPECT_EQ(QueryOne(dir / "t.db", "PRAGMA journal_mode"), "wal");
  // Foreign keys: a row for an unregistered frame is refused.
  EXPECT_THROW(db->Execute("INSERT INTO stage_timings (run_id, frame, stage, seconds) "
                           "VALUES (1, 42, 'x', 0)"),
               StoreError);
}

TEST(Database, WorksInMemory) {
  auto db = Database::Open(":memory:");
  RunStore runs(*db);
  runs.RegisterFrames({{0, 0.}, {1, 60.}});
  EXPECT_EQ(runs.CountFrames().pending, 2);
}

TEST(Database, StatementBindsAndReadsEveryKindOfValue) {
  auto db = Database::Open(":memory:");
  db->Execute("CREATE TABLE t (i INTEGER, r REAL, s TEXT, n REAL)");
  const std::optional<double> none;
  db->Execute("INSERT INTO t VALUES (?, ?, ?, ?)", std::int64_t{1} << 40, 2.5, "text", none);
  db->Execute("INSERT INTO t VALUES (?, ?, ?, ?)", 7, 0.125, std::string("more"),
              std::optional<double>(3.));
  Statement st = db->Prepare("SELECT i, r, s, n FROM t ORDER BY i DESC");
  ASSERT_TRUE(st.Step());
  std::int64_t i = 0;
  double r = 0.;
  std::string s;
  std::optional<double> n = 1.;
  st.Read(i, r, s, n);
  EXPECT_EQ(i, std::int64_t{1} << 40);
  EXPECT_EQ(r, 2.5);
  EXPECT_EQ(s, "text");
  EXPECT_FALSE(n.has_value());
  ASSERT_TRUE(st.Step());
  int small = 0;
  st.Read(small, r, s, n);
  EXPECT_EQ(small, 7);
  EXPECT_EQ(n, 3.);
  EXPECT_FALSE(st.Step());
}

TEST(Database, NestedTransactionsJoinTheOutermostAndRollBackTogether) {
  auto db = Database::Open(":memory:");
  db->Execute("CREATE TABLE t (x INTEGER)");
  db->Transaction([&] {
    db->Execute("INSERT INTO t VALUES (1)");
    db->Transaction([&] { db->Execute("INSERT INTO t VALUES (2)"); });
  });
  auto count = [&] {
    Statement st = db->Prepare("SELECT COUNT(*) FROM t");
    return st.Step() ? st.Int(0) : -1;
  };
  EXPECT_EQ(count(), 2);
  // An inner failure dooms the outer transaction even when the outer body catches it.
  EXPECT_THROW(db->Transaction([&] {
    db->Execute("INSERT INTO t VALUES (3)");
    try {
      db->Transaction([&] {
        db->Execute("INSERT INTO t VALUES (4)");
        throw Error("inner step failed");
      });
    } catch (const Error&) {
    }
  }),
               StoreError);
  EXPECT_EQ(count(), 2);
  // The connection is usable afterwards.
  db->Transaction([&] { db->Execute("INSERT INTO t VALUES (5)"); });
  EXPECT_EQ(count(), 3);
}

TEST(Database, RefusesANewerSchema) {
  testing::TempDir dir;
  { Database::Open(dir / "new.db"); }
  sqlite3* db = nullptr;
  sqlite3_open((dir / "new.db").c_str(), &db);
  sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  try {
    Database::Open(dir / "new.db");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("new.db"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos);
  }
}

TEST(Database, ErrorsNameTheDatabase) {
  testing::TempDir dir;
  try {
    Database::Open(dir / "no" / "such" / "folder" / "x.db");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("x.db"), std::string::npos) << e.what();
  }
}

TEST(Database, InspectsReadOnlyWithoutMigrating) {
  testing::TempDir dir;
  const auto path = dir / "old.db";
  {
    auto v1 = Database::Open(path, {.target_version = 1});
    RunStore(*v1).RegisterFrames({{0, 0.}, {1, 60.}});
  }
  const DatabaseStatus status = Database::Inspect(path);
  EXPECT_EQ(status.schema_version, 1);
  EXPECT_EQ(status.frames.pending, 2);
  EXPECT_EQ(status.calibrations, 0);
  EXPECT_EQ(QueryOne(path, "PRAGMA user_version"), "1");
  EXPECT_FALSE(Database::Inspect(dir / "none.db").exists);
}

TEST(RunStore, FrameStates) {
  auto db = Database::Open(":memory:");
  RunStore runs(*db);
  runs.RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
  const auto run = runs.BeginRun({"process", "test", "{\"jobs\":1}"});
  db->Execute(
      "INSERT INTO calibrations (created_utc, yaml_path, inputs_json, quality_json, "
      "verdict) VALUES ('t', 'calibration.yaml', '{}', '{}', 'good')");
  const std::int64_t calibration = db->LastInsertRowId();
  runs.SetFrameStatus(0, FrameStatus::kDone, run, "", calibration);
  runs.SetFrameStatus(1, FrameStatus::kFailed, run, "cam2: image missing");
  const FrameCounts c = runs.CountFrames();
  EXPECT_EQ(c.done, 1);
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.pending, 1);
  EXPECT_EQ(runs.Frame(0)->calibration_id, calibration);
  EXPECT_EQ(runs.Frame(0)->run_id, run);
  EXPECT_EQ(runs.Frame(1)->reason, "cam2: image missing");
  EXPECT_FALSE(runs.Frame(1)->calibration_id.has_value());
  EXPECT_EQ(runs.FramesWithStatus(FrameStatus::kPending), std::vector<int>{2});
  // Re-registering keeps the state; RegisterFrame leaves an existing frame alone.
  runs.RegisterFrames({{0, 0.}, {3, 180.}});
  runs.RegisterFrame(0, 999.);
  EXPECT_EQ(runs.Frame(0)->status, FrameStatus::kDone);
  EXPECT_EQ(runs.Frame(0)->timestamp_s, 0.);
  EXPECT_EQ(runs.CountFrames().total(), 4);
  EXPECT_THROW(runs.SetFrameStatus(99, FrameStatus::kDone, run, ""), StoreError);
  EXPECT_EQ(runs.Run(run)->info.options_json, "{\"jobs\":1}");
  EXPECT_FALSE(runs.Run(run + 1).has_value());
}

TEST(RunStore, MarksRunsOfDeadProcessesInterrupted) {
  testing::TempDir dir;
  const auto path = dir / "runs.db";
  {
    auto db = Database::Open(path);
    RunStore(*db).BeginRun({"process", "test", "{}"});
  }
  // Pretend the run belonged to a process that has died.
  sqlite3* raw = nullptr;
  sqlite3_open(path.c_str(), &raw);
  sqlite3_exec(raw, "UPDATE runs SET pid = 2147483646", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  auto db = Database::Open(path);
  RunStore store(*db);
  const auto second = store.BeginRun({"process", "test", "{}"});
  auto runs = store.Runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].status, RunStatus::kInterrupted);
  EXPECT_EQ(runs[1].status, RunStatus::kRunning);
  store.FinishRun(second, RunStatus::kFinished);
  EXPECT_EQ(store.Runs()[1].status, RunStatus::kFinished);
  EXPECT_FALSE(store.Runs()[1].finished_utc.empty());
}

// The event log (v7): events come back in the order added, with their kind, frame, pair, run
// and a UTC stamp; the kind is checked by the schema.
TEST(EventStore, KeepsEventsInOrderWithTheirFrameAndRun) {
  testing::TempDir dir;
  auto db = Database::Open(dir / "t.db");
  const std::int64_t run = RunStore(*db).BeginRun({"monitor", "test", "{}"});
  EventStore events(*db);
  events.Add({EventKind::kAlarm, 6, "B", "pair B jumped 4.00 mm", run});
  events.Add({EventKind::kFrameFailed, 7, "", "missing image(s): frames/000007/cam2.png", run});
  events.Add({EventKind::kNote, std::nullopt, "", "operator: specimen cracked at the base", {}});
  const std::vector<Event> all = events.Events();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].kind, EventKind::kAlarm);
  EXPECT_EQ(all[0].frame, 6);
  EXPECT_EQ(all[0].pair, "B");
  EXPECT_EQ(all[0].run_id, run);
  EXPECT_EQ(all[1].kind, EventKind::kFrameFailed);
  EXPECT_EQ(all[1].message, "missing image(s): frames/000007/cam2.png");
  EXPECT_FALSE(all[2].frame.has_value());
  EXPECT_FALSE(all[2].run_id.has_value());
  EXPECT_EQ(all[2].utc.size(), 20u) << all[2].utc;  // YYYY-MM-DDTHH:MM:SSZ
  EXPECT_EQ(ToString(EventKind::kMark), "mark");
  EXPECT_THROW(db->Execute("INSERT INTO events (utc, kind, message) VALUES ('t', 'gossip', 'x')"),
               StoreError);
}

}  // namespace
}  // namespace tubescope
