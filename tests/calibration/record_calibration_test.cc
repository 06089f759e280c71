// Calibration of simulated records against the simulator's ground truth.
#include "calibration/record_calibration.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "acquisition/sim/simulate_record.h"
#include "core/pose.h"
#include "tests/calibration/sim_truth.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

struct Errors {
  double f_rel = 0., c_px = 0., baseline_mm = 0., pose_mm = 0., pose_deg = 0.;
};

Errors CalibrateAndCompare(const std::string& preset, const fs::path& dir, CalibrationRun* out) {
  sim::SimConfig config = sim::Preset(preset);
  config.frames = 1;
  sim::SimulateRecord(config, dir / "rec", dir / "truth");
  const TestRecord record = TestRecord::Open(dir / "rec");
  const CalibrationRun run = CalibrateRecord(record);
  const testing::Truth truth = testing::ReadTruth(dir / "truth");
  Errors e;
  for (const CameraCalibration& c : run.calibration.cameras) {
    const testing::TrueCamera& t = truth.cameras.at(c.id);
    for (int i = 0; i < 2; ++i) {
      e.f_rel = std::max(e.f_rel, std::abs(c.K.at<double>(i, i) / t.K.at<double>(i, i) - 1.));
      e.c_px = std::max(e.c_px, std::abs(c.K.at<double>(i, 2) - t.K.at<double>(i, 2)));
    }
    const PoseDelta delta = PoseDifference(c.T_world_cam, t.T_world_cam);
    const double mm = delta.millimetres, deg = delta.degrees;
    std::printf("%s %s: fx %+.3f fy %+.3f cx %+.3f cy %+.3f px, pose %.3f mm %.4f deg\n",
                preset.c_str(), c.id.c_str(), c.K.at<double>(0, 0) - t.K.at<double>(0, 0),
                c.K.at<double>(1, 1) - t.K.at<double>(1, 1),
                c.K.at<double>(0, 2) - t.K.at<double>(0, 2),
                c.K.at<double>(1, 2) - t.K.at<double>(1, 2), mm, deg);
    e.pose_mm = std::max(e.pose_mm, mm);
    e.pose_deg = std::max(e.pose_deg, deg);
  }
  for (const PairCalibration& p : run.calibration.pairs) {
    e.baseline_mm = std::max(e.baseline_mm, std::abs(p.baseline_mm - truth.baseline_mm.at(p.id)));
  }
  *out = run;
  return e;
}

void ExpectAccurate(const std::string& preset) {
  testing::TempDir dir;
  CalibrationRun run;
  const Errors e = CalibrateAndCompare(preset, dir.path(), &run);
  ::testing::Test::RecordProperty("f_rel", std::to_string(e.f_rel));
  ::testing::Test::RecordProperty("c_px", std::to_string(e.c_px));
  ::testing::Test::RecordProperty("baseline_mm", std::to_string(e.baseline_mm));
  ::testing::Test::RecordProperty("pose_mm", std::to_string(e.pose_mm));
  ::testing::Test::RecordProperty("pose_deg", std::to_string(e.pose_deg));
  EXPECT_LT(e.f_rel, 0.002) << preset;
  EXPECT_LT(e.c_px, 1.0) << preset;
  EXPECT_LT(e.baseline_mm, 0.3) << preset;
  EXPECT_LT(e.pose_mm, 0.5) << preset;
  EXPECT_LT(e.pose_deg, 0.05) << preset;
  EXPECT_EQ(run.verdict, Verdict::kGood) << preset;
}

TEST(RecordCalibration, ChessboardRecordMatchesTruth) { ExpectAccurate("default"); }
TEST(RecordCalibration, CircleGridRecordMatchesTruth) { ExpectAccurate("circles-board"); }

}  // namespace
}  // namespace tubescope
