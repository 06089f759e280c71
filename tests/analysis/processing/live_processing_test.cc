// The live processing stage on a simulated record: shots handed over faster than they can be
// measured are all measured, the newest first and the pushed-out ones back-filled; a stop
// finishes the frame in progress and leaves the others pending in the store.
#include "analysis/processing/live_processing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

#include "acquisition/sim/sim_rig.h"
#include "core/database/event_store.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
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
    if (r.processed.frame == 2) {
      EXPECT_FALSE(r.backfilled);
      newest_seen = true;
    }
    if (r.backfilled) {
      EXPECT_TRUE(newest_seen) << "frame " << r.processed.frame << " back-filled before the newest";
      backfilled.push_back(r.processed.frame);
    }
  }
  EXPECT_TRUE(std::is_sorted(backfilled.begin(), backfilled.end()));
  for (const LiveResult& r : results) {
    EXPECT_TRUE(r.processed.ok) << r.processed.message;
    EXPECT_FALSE(r.processed.result.measurements.empty());
    EXPECT_EQ(r.processed.result.stagger.size(), 1u);  // two pairs: one moved onto the other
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

// The bulge watch on the live path: shots of a column that starts to buckle in its 4th cycle, one
// at a time as an acquisition hands them over, while the controller's log grows beside them (the
// lines up to each shot's time, the last one half written): every frame gets its cycle from
// the log, the bulge is watched, and the onset is raised once, as an event, for the frame the
// offline export finds (7), when the next frame confirms it.
TEST(LiveBulgeWatch, RaisesTheOnsetOnceAndFollowsTheGrowingControllerLog) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyBucklingRecordCalibrated(rec);
  const sim::SimConfig config = testing::BucklingConfig();
  const sim::SimRig truth(config);
  const std::string full =
      testing::ReadFile(testing::BucklingRecord().string() + ".truth/controller_log.csv");
  const fs::path log = tmp / "growing.csv";
  // The log up to controller time t (its lines are "time",...; the header's 6 lines first).
  auto write_log_until = [&](double t_controller) {
    std::string out;
    std::size_t pos = 0;
    int line = 0;
    while (pos < full.size()) {
      const std::size_t end = full.find('\n', pos);
      const std::string l = full.substr(pos, end - pos);
      if (++line > 6 && std::stod(l.substr(1)) > t_controller) break;
      out += l + "\n";
      pos = end + 1;
    }
    testing::WriteFile(log, out + "\"" + std::to_string(t_controller + 0.25) + "\",\"0.");
  };
  const TestRecord record = TestRecord::Open(rec);
  std::mutex m;
  std::vector<LiveResult> results;
  LiveProcessingOptions o;
  o.controller_log = log;
  o.log_offset_s = config.controller_offset_s;
  {
    auto db = Database::Open(record.database_path());
    const auto run = RunStore(*db).BeginRun({"test", "", "{}"});
    LiveProcessor p(record, run, o, [&](const LiveResult& r) {
      std::lock_guard<std::mutex> lock(m);
      results.push_back(r);
    });
    for (int f = 0; f < config.frames; ++f) {
      write_log_until(truth.TimestampAt(f) - config.controller_offset_s + 1.);
      p.Submit(f);
      for (int wait = 0; wait < 6000; ++wait) {  // as shots come: one measured before the next
        {
          std::lock_guard<std::mutex> lock(m);
          if (static_cast<int>(results.size()) > f) break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    EXPECT_TRUE(p.Finish(false).empty());
  }
  ASSERT_EQ(results.size(), static_cast<std::size_t>(config.frames));
  int onsets = 0;
  for (const LiveResult& r : results) {
    const int f = r.processed.frame;
    ASSERT_TRUE(r.processed.ok) << r.processed.message;
    ASSERT_TRUE(r.load.has_value()) << "frame " << f << " " << r.log_problem;
    EXPECT_EQ(r.load->cycle, truth.CycleAt(truth.TimestampAt(f))) << "frame " << f;
    ASSERT_TRUE(r.bulge.has_value() && r.bulge->ok) << "frame " << f;
    if (!r.bulge_onset.empty()) {
      ++onsets;
      EXPECT_EQ(f, 8) << r.bulge_onset;  // confirmed by the frame after the onset
      EXPECT_NE(r.bulge_onset.find("bulge onset at frame 7"), std::string::npos) << r.bulge_onset;
    }
  }
  EXPECT_EQ(onsets, 1);
  auto db = Database::Open(record.database_path());
  int stored = 0;
  for (const Event& e : EventStore(*db).Events()) {
    stored += e.message.find("bulge onset") != std::string::npos && e.frame == 7;
  }
  EXPECT_EQ(stored, 1);
  ASSERT_TRUE(LoadHistoryStore(*db).Load().has_value());  // the log as last read, stored
}

// A live run that resumes a record whose first 9 frames were processed before it (the buckle
// began at frame 7, unseen by this run): its bulge is measured against the record's first
// frame, not its own first shot, so the buckle is seen and the onset raised (for frame 9, the
// first this run saw beyond the band, confirmed by frame 10).
TEST(LiveBulgeWatch, AResumedRunMeasuresAgainstTheRecordsFirstFrame) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyBucklingRecordCalibrated(rec);
  const TestRecord record = TestRecord::Open(rec);
  {
    auto db = Database::Open(record.database_path());
    const auto run = RunStore(*db).BeginRun({"process", "", "{}"});
    ProcessOptions po;
    po.last_frame = 8;
    po.pipeline.uncertainty.samples = 0;
    EXPECT_EQ(ProcessRecord(record, *db, run, po).processed, 9);
  }
  std::mutex m;
  std::vector<LiveResult> results;
  {
    auto db = Database::Open(record.database_path());
    const auto run = RunStore(*db).BeginRun({"monitor", "", "{}"});
    LiveProcessor p(record, run, {}, [&](const LiveResult& r) {
      std::lock_guard<std::mutex> lock(m);
      results.push_back(r);
    });
    for (int f = 9; f < 12; ++f) {
      p.Submit(f);
      for (int wait = 0; wait < 6000; ++wait) {
        {
          std::lock_guard<std::mutex> lock(m);
          if (static_cast<int>(results.size()) > f - 9) break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    EXPECT_TRUE(p.Finish(false).empty());
  }
  ASSERT_EQ(results.size(), 3u);
  const sim::SimRig truth(testing::BucklingConfig());
  for (const LiveResult& r : results) {
    ASSERT_TRUE(r.bulge.has_value() && r.bulge->ok) << "frame " << r.processed.frame;
    const double want = truth.SpecimenAt(r.processed.frame).PeakRadialDeviation().deviation_mm;
    EXPECT_NEAR(r.bulge->amplitude_mm, want, 0.3) << "frame " << r.processed.frame;
  }
  EXPECT_NE(results[1].bulge_onset.find("bulge onset at frame 9"), std::string::npos)
      << results[1].bulge_onset;
}

}  // namespace
}  // namespace tubescope
