// Faults while `tubescope process` works: the disk filling up (RLIMIT_FSIZE, with SIGXFSZ
// ignored, so writes fail as on a full disk) while meshes or the database are written, the
// database locked by another process, and SIGTERM. Each ends with a clear message and a clean
// stop, and the same command afterwards completes the record.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

extern char** environ;

namespace tubescope {
namespace {

namespace fs = std::filesystem;

class Faults : public ::testing::Test {
 protected:
  void SetUp() override {
    rec_ = tmp_ / "rec";
    testing::CopyThreeFrameRecordCalibrated(rec_);
  }
  // `tubescope process` through bash with a file size limit (KiB) and SIGXFSZ ignored.
  testing::CommandResult ProcessWithFileLimit(int kib) {
    return testing::RunCommand(
        {"bash", "-c",
         "trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec \"$0\" process \"$1\" --jobs 1",
         TUBESCOPE_BIN, rec_.string()});
  }
  FrameCounts Counts() {
    auto db = Database::Open(rec_ / "results" / "tubescope.db");
    EXPECT_EQ(db->IntegrityCheck(), "ok");
    return RunStore(*db).CountFrames();
  }
  void ExpectResumable() {
    const auto r = testing::RunTubescope({"process", rec_.string()});
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_EQ(Counts().done, 3);
  }
  testing::TempDir tmp_;
  fs::path rec_;
};

TEST_F(Faults, DiskFullWhileWritingMeshesFailsThoseFramesAndResumes) {
  // 600 KiB: the database and its write-ahead log (~310 KB when every frame fails) fit, no
  // mesh (~1 MB) does.
  const auto r = ProcessWithFileLimit(600);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("FAILED frame 0: " + (rec_ / "results" / "meshes" / "000000.ply").string()),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("File too large"), std::string::npos) << r.out;
  EXPECT_EQ(Counts().failed, 3);
  EXPECT_TRUE(fs::is_empty(rec_ / "results" / "meshes")) << "a partial mesh was left";
  ExpectResumable();
}

TEST_F(Faults, DiskFullWhileWritingTheDatabaseStopsWithOneLineAndResumes) {
  // 48 KiB: the schema does not fit in the database's write-ahead log.
  const auto r = ProcessWithFileLimit(48);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const std::string last = r.err.substr(r.err.rfind("tubescope: error:"));
  EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << r.err;
  EXPECT_NE(last.find("tubescope.db"), std::string::npos) << last;
  ExpectResumable();
}

TEST_F(Faults, ADatabaseLockedByAnotherProcessIsNamedAndWaitedOut) {
  ASSERT_EQ(testing::RunTubescope({"process", rec_.string(), "--frames", "0"}).exit_code, 0);
  // Another process holds the write lock for 14 s (longer than the 10 s busy timeout).
  pid_t locker = 0;
  const std::string db = (rec_ / "results" / "tubescope.db").string();
  std::vector<char*> argv{const_cast<char*>(TUBESCOPE_DB_LOCKER), const_cast<char*>(db.c_str()),
                          const_cast<char*>("14"), nullptr};
  ASSERT_EQ(posix_spawn(&locker, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto r = testing::RunTubescope({"process", rec_.string()});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("tubescope.db"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is another tubescope writing to this record?"), std::string::npos) << r.err;
  int status = 0;
  waitpid(locker, &status, 0);
  EXPECT_EQ(Counts().done, 1);  // what was there is intact
  ExpectResumable();
}

TEST_F(Faults, SigtermFinishesTheFrameInProgressAndLeavesTheRestPending) {
  const fs::path out = tmp_ / "out.txt", err = tmp_ / "err.txt";
  const std::string cmd = "exec \"$0\" process \"$1\" --jobs 1 >\"$2\" 2>\"$3\"";
  const std::string bin = TUBESCOPE_BIN, rec = rec_.string(), o = out.string(), e = err.string();
  std::vector<char*> argv{const_cast<char*>("bash"),      const_cast<char*>("-c"),
                          const_cast<char*>(cmd.c_str()), const_cast<char*>(bin.c_str()),
                          const_cast<char*>(rec.c_str()), const_cast<char*>(o.c_str()),
                          const_cast<char*>(e.c_str()),   nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawnp(&pid, "bash", nullptr, nullptr, argv.data(), environ), 0);
  // SIGTERM once the first frame is stored.
  int done = 0;
  for (int i = 0; i < 600 && done < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    try {
      done = Database::Inspect(rec_ / "results" / "tubescope.db").frames.done;
    } catch (const std::exception&) {
    }
  }
  ASSERT_GE(done, 1) << testing::ReadFile(err);
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed instead of stopping";
  EXPECT_EQ(WEXITSTATUS(status), 130) << testing::ReadFile(out) << testing::ReadFile(err);
  EXPECT_NE(testing::ReadFile(err).find("stopped by a signal"), std::string::npos)
      << testing::ReadFile(err);
  const FrameCounts c = Counts();
  EXPECT_GE(c.done, 1);
  EXPECT_GE(c.pending, 1) << "the signal came too late to leave anything pending";
  {
    auto db = Database::Open(rec_ / "results" / "tubescope.db");
    EXPECT_EQ(RunStore(*db).Runs().back().status, RunStatus::kInterrupted);
  }
  ExpectResumable();
}

}  // namespace
}  // namespace tubescope
