// End-to-end tests of the tubescope binary: exit codes, --help, info.
#include <gtest/gtest.h>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/util/version.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;
using testing::RunTubescope;
const fs::path kMinimal = fs::path(TUBESCOPE_TEST_DATA_DIR) / "record-minimal";

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(Cli, Version) {
  auto r = RunTubescope({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("tubescope " + VersionNumber()), std::string::npos) << r.out;
}

TEST(Cli, HelpListsEveryCommand) {
  auto r = RunTubescope({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* cmd :
       {"demo", "simulate", "calibrate", "process", "export", "report", "view", "acquire",
        "monitor", "cameras", "acquire-calibration", "info", "merge", "status", "cluster-task"}) {
    EXPECT_NE(r.out.find(cmd), std::string::npos) << cmd;
    auto sub = RunTubescope({cmd, "--help"});
    EXPECT_EQ(sub.exit_code, 0) << cmd;
    EXPECT_NE(sub.out.find("Usage"), std::string::npos) << cmd << ": " << sub.out;
  }
}

TEST(Cli, UsageErrorsExitWith2OnOneLine) {
  auto r = RunTubescope({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
  r = RunTubescope({});
  EXPECT_EQ(r.exit_code, 2);
  r = RunTubescope({"info"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("record"), std::string::npos) << r.err;
  r = RunTubescope({"info", "/no/such/record"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/no/such/record"), std::string::npos) << r.err;
  EXPECT_EQ(Lines(r.err.substr(0, r.err.find("Run 'tubescope"))), 1) << r.err;
}

TEST(Cli, InfoSummarizesAHandMadeRecord) {
  auto r = RunTubescope({"info", kMinimal.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string& o = r.out;
  EXPECT_NE(o.find("Cameras    4 in 2 stereo pairs"), std::string::npos) << o;
  EXPECT_NE(o.find("chessboard 9x6, 25 mm"), std::string::npos) << o;
  EXPECT_NE(o.find("chessboard 12x9, 40 mm"), std::string::npos) << o;
  EXPECT_NE(o.find("sections at 150, 450 mm"), std::string::npos) << o;
  EXPECT_NE(o.find("pair A    (cam0 + cam1): 3 complete stereo views"), std::string::npos) << o;
  EXPECT_NE(o.find("pair B    (cam2 + cam3): 2 complete stereo views, 1 with a missing image"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("world: 3 of 4 cameras (missing: cam3)"), std::string::npos) << o;
  EXPECT_NE(o.find("Frames     3 in index.csv, 2 with every camera's image"), std::string::npos)
      << o;
  EXPECT_NE(o.find("missing images in frames 1"), std::string::npos) << o;
  EXPECT_NE(o.find("folders not in index.csv: 3"), std::string::npos) << o;
  EXPECT_NE(o.find("Laser      4 readings"), std::string::npos) << o;
  EXPECT_NE(o.find("Database   none yet"), std::string::npos) << o;
  EXPECT_FALSE(fs::exists(kMinimal / "results")) << "info must not write";
}

TEST(Cli, InfoShowsDatabaseStatus) {
  testing::TempDir dir;
  testing::CopyTree(kMinimal, dir / "rec");
  fs::create_directories(dir / "rec" / "results");
  {
    auto db = Database::Open(dir / "rec" / "results" / "tubescope.db");
    RunStore runs(*db);
    ResultStore results(*db);
    runs.RegisterFrames({{0, 0.}, {1, 60.}, {2, 120.}});
    const auto run = runs.BeginRun({"process", "test", "{}"});
    FrameRows r;
    r.frame = 0;
    r.run_id = run;
    r.measurements = {{0, 150., 203.1, Method::kCorrected}};
    results.CommitFrame(r);
    results.MarkFrameFailed(1, run, "cam2 missing");
    runs.FinishRun(run, RunStatus::kFinished);
  }
  auto r = RunTubescope({"info", (dir / "rec").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Database   schema v" + std::to_string(Database::LatestSchemaVersion()) +
                       ", integrity ok"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("frames: 1 done, 1 failed, 1 pending; 1 measurements, 1 runs"),
            std::string::npos)
      << r.out;
}

TEST(Cli, RuntimeErrorsExitWith1NamingTheFault) {
  testing::TempDir dir;
  testing::CopyTree(kMinimal, dir / "rec");
  const fs::path rig = dir / "rec" / "rig.yaml";
  std::string text = testing::ReadFile(rig);
  text.replace(text.find("side: right, serial: \"SIM-3\""), 28, "side: up, serial: \"SIM-3\"");
  testing::WriteFile(rig, text);
  auto r = RunTubescope({"info", (dir / "rec").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(rig.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'cameras[3].side'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected 'left' or 'right', got 'up'"), std::string::npos) << r.err;
}

// A database a later TubeScope wrote (a higher schema version): `info` says which TubeScope
// wrote it and that this one only reads it; `process` refuses it, naming the file.
TEST(Info, ANewerDatabaseSaysWhoWroteItAndThatThisOneOnlyReadsIt) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyThreeFrameRecordCalibrated(rec);
  {
    auto db = Database::Open(rec / "results" / "tubescope.db");
    RunStore(*db).BeginRun({"process", "9.9.0", "{}"});
    db->Execute("PRAGMA user_version = 999");
  }
  const auto info = testing::RunTubescope({"info", rec.string()});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("schema v999, written by a newer TubeScope (9.9.0) than this one"),
            std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("it only reads what it knows of it"), std::string::npos) << info.out;
  const auto process = testing::RunTubescope({"process", rec.string()});
  EXPECT_EQ(process.exit_code, 1);
  EXPECT_NE(process.err.find("tubescope.db: database schema version 999 is newer"),
            std::string::npos)
      << process.err;
}

}  // namespace
}  // namespace tubescope
