#include "core/record/test_record.h"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "core/database/record_summary.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;
const fs::path kMinimal = fs::path(TUBESCOPE_TEST_DATA_DIR) / "record-minimal";

TEST(TestRecord, EnumeratesCalibrationViews) {
  TestRecord r = TestRecord::Open(kMinimal);
  auto a = r.StereoViews("A");
  ASSERT_EQ(a.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a[i].index, i);
    EXPECT_TRUE(a[i].missing.empty());
    EXPECT_EQ(a[i].images.at("cam0").filename(), fmt::format("{:03d}_cam0.png", i));
  }
  std::vector<fs::path> ignored;
  auto b = r.StereoViews("B", &ignored);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[2].missing, std::vector<std::string>{"cam3"});
  ASSERT_EQ(ignored.size(), 1u);
  EXPECT_EQ(ignored[0].filename(), "notes.txt");
  EXPECT_THROW(r.StereoViews("Z"), Error);

  auto world = r.WorldViews();
  EXPECT_EQ(world.size(), 3u);
  EXPECT_FALSE(world.count("cam3"));
}

TEST(TestRecord, EnumeratesFrames) {
  TestRecord r = TestRecord::Open(kMinimal);
  auto frames = r.Frames();
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].frame, 1);
  EXPECT_DOUBLE_EQ(frames[1].timestamp_s, 60.0);
  EXPECT_EQ(frames[1].line, 3);
  EXPECT_EQ(frames[1].missing, std::vector<std::string>{"cam2"});
  EXPECT_EQ(frames[2].images.size(), 4u);
  EXPECT_EQ(frames[2].dir.filename(), "000002");
  EXPECT_EQ(r.UnindexedFrameDirs(), std::vector<int>{3});
  EXPECT_EQ(r.frame_image(7, "cam1"), r.root() / "frames" / "000007" / "cam1.png");
}

TEST(TestRecord, ParsesLaserReadings) {
  TestRecord r = TestRecord::Open(kMinimal);
  auto laser = r.LaserReadings();
  ASSERT_TRUE(laser.has_value());
  ASSERT_EQ(laser->size(), 4u);
  EXPECT_DOUBLE_EQ((*laser)[2].timestamp_s, 60.0);
  EXPECT_DOUBLE_EQ((*laser)[2].height_mm, 150.);
  EXPECT_DOUBLE_EQ((*laser)[2].diameter_mm, 203.4);
  EXPECT_EQ((*laser)[2].line, 4);
}

class RecordCopy : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_ / "rec";
    testing::CopyTree(kMinimal, root_);
  }
  std::string ErrorOf(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  testing::TempDir dir_;
  fs::path root_;
};

TEST_F(RecordCopy, IndexErrorsNameTheLine) {
  TestRecord r = TestRecord::Open(root_);
  const fs::path index = root_ / "frames" / "index.csv";
  testing::WriteFile(index, "frame,timestamp_s\n0,0.0\n1,abc\n");
  std::string msg = ErrorOf([&] { r.Frames(); });
  EXPECT_NE(msg.find("index.csv:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("timestamp_s"), std::string::npos) << msg;

  testing::WriteFile(index, "frame,timestamp_s\n0,0.0\nx1,60\n");
  msg = ErrorOf([&] { r.Frames(); });
  EXPECT_NE(msg.find("index.csv:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected an integer"), std::string::npos) << msg;

  testing::WriteFile(index, "frame,timestamp_s\n0,0.0\n1,60\n0,120\n");
  msg = ErrorOf([&] { r.Frames(); });
  EXPECT_NE(msg.find("index.csv:4:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("listed twice (first on line 2)"), std::string::npos) << msg;

  testing::WriteFile(index, "frame,time\n0,0.0\n");
  msg = ErrorOf([&] { r.Frames(); });
  EXPECT_NE(msg.find("no column 'timestamp_s'"), std::string::npos) << msg;

  testing::WriteFile(index, "frame,timestamp_s\n0,0.0,7\n");
  msg = ErrorOf([&] { r.Frames(); });
  EXPECT_NE(msg.find("index.csv:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected 2 comma-separated values"), std::string::npos) << msg;
}

TEST_F(RecordCopy, LaserErrorsNameTheLine) {
  TestRecord r = TestRecord::Open(root_);
  testing::WriteFile(root_ / "reference" / "laser.csv",
                     "timestamp_s,height_mm,diameter_mm\n0,150,203\n60,450,-1\n");
  std::string msg = ErrorOf([&] { r.LaserReadings(); });
  EXPECT_NE(msg.find("laser.csv:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("diameter_mm"), std::string::npos) << msg;
  fs::remove(root_ / "reference" / "laser.csv");
  EXPECT_FALSE(r.LaserReadings().has_value());
}

TEST_F(RecordCopy, MissingIndexMeansNoFrames) {
  fs::remove(root_ / "frames" / "index.csv");
  TestRecord r = TestRecord::Open(root_);
  EXPECT_TRUE(r.Frames().empty());
  EXPECT_EQ(r.UnindexedFrameDirs().size(), 4u);
}

TEST_F(RecordCopy, BadRigNamesTheFile) {
  testing::WriteFile(root_ / "rig.yaml", "%YAML:1.0\n---\nunits: mm\n");
  try {
    TestRecord::Open(root_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((root_ / "rig.yaml").string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'cameras'"), std::string::npos);
  }
}

TEST_F(RecordCopy, ResultPathsStayInsideResults) {
  TestRecord r = TestRecord::Open(root_);
  EXPECT_EQ(r.ResultPath("meshes/000001.ply"), r.root() / "results" / "meshes" / "000001.ply");
  EXPECT_THROW(r.ResultPath("../rig.yaml"), Error);
  EXPECT_THROW(r.ResultPath("/etc/passwd"), Error);
}

// What a processing run does to a record, in miniature: results/, the database, a result file.
void SimulateRun(const TestRecord& r) {
  r.PrepareResults();
  auto db = Database::Open(r.database_path());
  RunStore store(*db);
  store.SetRecord(r.root().string(), "sha");
  const auto run = store.BeginRun({"process", "test", "{}"});
  std::vector<std::pair<int, double>> frames;
  for (const FrameEntry& f : r.Frames()) frames.emplace_back(f.frame, f.timestamp_s);
  store.RegisterFrames(frames);
  for (const FrameEntry& f : r.Frames()) {
    if (!f.missing.empty()) {
      store.SetFrameStatus(f.frame, FrameStatus::kFailed, run, "missing image of " + f.missing[0]);
      continue;
    }
    db->Execute("INSERT INTO stage_timings (run_id, frame, stage, seconds) VALUES (?, ?, ?, ?)",
                run, f.frame, "test", 0.1);
    store.SetFrameStatus(f.frame, FrameStatus::kDone, run, "");
  }
  testing::WriteFile(r.ResultPath("measurements.csv"), "frame,timestamp_s,height_mm,diameter_mm\n");
  store.FinishRun(run, RunStatus::kFinished);
}

TEST_F(RecordCopy, RunWritesNothingOutsideResults) {
  const auto before = testing::ChecksumTree(root_, "results");
  TestRecord r = TestRecord::Open(root_);
  SimulateRun(r);
  EXPECT_TRUE(fs::exists(root_ / "results" / "tubescope.db"));
  EXPECT_EQ(testing::ChecksumTree(root_, "results"), before);
}

TEST_F(RecordCopy, ReadOnlyRecordIsNeverTouched) {
  testing::SetTreeWritable(root_, false);
  const auto before = testing::ChecksumTree(root_);
  // Without a results override the marking is honoured (even for root), with a clear error.
  TestRecord plain = TestRecord::Open(root_);
  try {
    plain.PrepareResults();
    FAIL() << "a read-only record must not get a results/ folder";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("read-only"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--results"), std::string::npos) << e.what();
  }
  // With results elsewhere the run goes through and the record stays bit-identical.
  TestRecord r = TestRecord::Open(root_, dir_ / "elsewhere");
  SimulateRun(r);
  EXPECT_TRUE(fs::exists(dir_ / "elsewhere" / "tubescope.db"));
  EXPECT_EQ(testing::ChecksumTree(root_), before);
  EXPECT_FALSE(fs::exists(root_ / "results"));
}

TEST(RecordSummary, CountsEverything) {
  TestRecord r = TestRecord::Open(kMinimal);
  RecordSummary s = Summarize(r);
  ASSERT_EQ(s.pairs.size(), 2u);
  EXPECT_EQ(s.pairs[0].views_complete, 3);
  EXPECT_EQ(s.pairs[1].views_complete, 2);
  EXPECT_EQ(s.pairs[1].views_incomplete, 1);
  EXPECT_EQ(s.world_present.size(), 3u);
  EXPECT_EQ(s.world_missing, std::vector<std::string>{"cam3"});
  EXPECT_EQ(s.frames_indexed, 3);
  EXPECT_EQ(s.frames_complete, 2);
  EXPECT_EQ(s.frames_missing_images, std::vector<int>{1});
  EXPECT_EQ(s.unindexed_frame_dirs, std::vector<int>{3});
  EXPECT_EQ(s.laser_readings, 4);
  EXPECT_FALSE(s.database.exists);
  EXPECT_FALSE(fs::exists(kMinimal / "results"));  // summarizing writes nothing
}

}  // namespace
}  // namespace tubescope
