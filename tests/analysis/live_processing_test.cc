// The live processing stage on a simulated record: shots handed over faster than they can be
// measured are all measured, the newest first and the pushed-out ones back-filled; a stop
// finishes the frame in progress and leaves the others pending in the store.
#include "analysis/live_processing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <vector>

#include "core/run_store.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {
namespace fs = std::filesystem;

class LiveProcessing : public ::testing::Test {
 protected:
  void SetUp() override { testing::CopyThreeFrameRecordCalibrated(rec_); }
  FrameCounts Counts() {
    auto db = Database::Open(rec_ / "results" / "tubescope.db");
    return RunStore(*db).CountFrames();
  }
  testing::TempDir tmp_;
  fs::path rec_ = tmp_ / "rec";
};

TEST_F(LiveProcessing, NewestFirstThenBackfill) {
  const TestRecord record = TestRecord::Open(rec_);
  std::mutex m;
  std::vector<LiveResult> results;
  LiveProcessingOptions o;
  o.queue_capacity = 1;
  {
    auto db = Database::Open(record.database_path());
    const auto run = RunStore(*db).BeginRun({"test", "", "{}"});
    LiveProcessor p(record, run, o, [&](const LiveResult& r) {
      std::lock_guard<std::mutex> lock(m);
      results.push_back(r);
    });
    for (int f = 0; f < 3; ++f) p.Submit(f);  // much faster than a frame is measured
    EXPECT_TRUE(p.Finish(false).empty());
    EXPECT_EQ(p.counts().processed, 3);
    EXPECT_GE(p.counts().backfilled, 1);
  }
  ASSERT_EQ(results.size(), 3u);
  // The worker took the first shot at once or found all three waiting; either way the newest
  // (2) comes before every back-filled one, and those go oldest first.
  EXPECT_FALSE(results[0].backfilled);
  std::vector<int> backfilled;
  bool newest_seen = false;
  for (const LiveResult& r : results) {
    if (r.attempt.frame == 2) {
      EXPECT_FALSE(r.backfilled);
      newest_seen = true;
    }
    if (r.backfilled) {
      EXPECT_TRUE(newest_seen) << "frame " << r.attempt.frame << " back-filled before the newest";
      backfilled.push_back(r.attempt.frame);
    }
  }
  EXPECT_TRUE(std::is_sorted(backfilled.begin(), backfilled.end()));
  for (const LiveResult& r : results) {
    EXPECT_TRUE(r.attempt.failure.empty()) << r.attempt.failure;
    EXPECT_FALSE(r.attempt.result.measurements.empty());
    EXPECT_EQ(r.attempt.result.stagger.size(), 1u);  // two pairs: one moved onto the other
    EXPECT_GT(r.latency_s, 0.);
  }
  EXPECT_GT(results[2].latency_s, results[0].latency_s);  // it waited for the others
  EXPECT_EQ(Counts().done, 3);
}

TEST_F(LiveProcessing, StopLeavesTheRestPending) {
  const TestRecord record = TestRecord::Open(rec_);
  std::set<int> left;
  {
    auto db = Database::Open(record.database_path());
    const auto run = RunStore(*db).BeginRun({"test", "", "{}"});
    LiveProcessor p(record, run, {}, {});
    for (int f = 0; f < 3; ++f) p.Submit(f);
    left = p.Finish(true);
  }
  EXPECT_GE(left.size(), 2u);
  const FrameCounts c = Counts();
  EXPECT_EQ(c.done, 3 - static_cast<int>(left.size()));
  // A later `process` completes them.
  auto db = Database::Open(record.database_path());
  const auto run = RunStore(*db).BeginRun({"process", "", "{}"});
  ProcessOptions po;
  po.jobs = 1;
  const ProcessSummary s = ProcessRecord(record, *db, run, po);
  EXPECT_EQ(s.processed, static_cast<int>(left.size()));
  EXPECT_EQ(RunStore(*db).CountFrames().done, 3);
}

}  // namespace
}  // namespace tubescope
