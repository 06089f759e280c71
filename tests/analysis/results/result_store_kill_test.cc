// Kill-safety: a writer process is SIGKILLed mid-run; the database must open, pass
// PRAGMA integrity_check, hold only whole frames, and the run must resume.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "tests/testing/temp_dir.h"

extern char** environ;

namespace tubescope {
namespace {

constexpr int kFrames = 40;
constexpr int kPerFrame = 400;

pid_t StartWriter(const std::filesystem::path& db, int sleep_ms) {
  const std::string frames = std::to_string(kFrames), per = std::to_string(kPerFrame),
                    sleep = std::to_string(sleep_ms), path = db.string();
  std::vector<char*> argv{const_cast<char*>(TUBESCOPE_RESULT_STORE_WRITER),
                          const_cast<char*>(path.c_str()),
                          const_cast<char*>(frames.c_str()),
                          const_cast<char*>(per.c_str()),
                          const_cast<char*>(sleep.c_str()),
                          nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  return pid;
}

// Every frame is either done with all of its rows, or pending with none.
void ExpectWholeFrames(Database& db) {
  const ResultStore store(db);
  for (const FrameRow& f : RunStore(db).Frames()) {
    const auto m = store.Measurements(f.frame);
    if (f.status == FrameStatus::kDone) {
      EXPECT_EQ(m.size(), static_cast<std::size_t>(kPerFrame)) << "frame " << f.frame;
      EXPECT_EQ(store.Artifacts(f.frame).size(), 1u) << "frame " << f.frame;
    } else {
      EXPECT_EQ(f.status, FrameStatus::kPending);
      EXPECT_TRUE(m.empty()) << "half-written frame " << f.frame;
    }
  }
}

TEST(ResultStoreKill, SigkillMidRunLeavesWholeFramesAndResumes) {
  testing::TempDir dir;
  const auto db = dir / "kill.db";
  const pid_t pid = StartWriter(db, 5);
  // Wait until a few frames are done, then kill at an arbitrary point inside the run.
  int done = 0;
  for (int i = 0; i < 2000 && done < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    try {
      done = Database::Inspect(db).frames.done;
    } catch (const std::exception&) {
      // the writer may be creating the schema
    }
  }
  ASSERT_GE(done, 5) << "writer made no progress";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the writer finished before it was killed";

  DatabaseStatus inspected = Database::Inspect(db);
  EXPECT_EQ(inspected.integrity, "ok");
  EXPECT_GT(inspected.frames.pending, 0);
  {
    auto store = Database::Open(db);
    EXPECT_EQ(store->IntegrityCheck(), "ok");
    ExpectWholeFrames(*store);
  }
  const int done_before_resume = inspected.frames.done;

  // Resume: a second writer processes only what is left.
  const pid_t again = StartWriter(db, 0);
  waitpid(again, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  auto store = Database::Open(db);
  const RunStore run_store(*store);
  EXPECT_EQ(run_store.CountFrames().done, kFrames);
  ExpectWholeFrames(*store);
  auto runs = run_store.Runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].status, RunStatus::kInterrupted);
  EXPECT_EQ(runs[1].status, RunStatus::kFinished);
  // Frames done before the kill kept their first run; the rest belong to the resumed run.
  int by_second = 0;
  for (const FrameRow& f : run_store.Frames()) by_second += f.run_id == runs[1].id;
  EXPECT_EQ(by_second, kFrames - done_before_resume);
}

}  // namespace
}  // namespace tubescope
