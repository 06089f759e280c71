// `tubescope calibrate` end to end on a small simulated record.
#include <gtest/gtest.h>

#include "acquisition/sim/simulate_record.h"
#include "calibration/calibration.h"
#include "calibration/calibration_store.h"
#include "core/database/run_store.h"
#include "core/util/checksum.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

void MakeRecord(const fs::path& dir) {
  sim::SimConfig c = sim::Preset("default");
  c.frames = 1;
  c.views_per_pair = 7;
  sim::ScaleImages(&c, 0.5);
  sim::SimulateRecord(c, dir / "rec", dir / "rec.truth");
}

TEST(CalibrateCli, WritesYamlReportAndStoreRow) {
  testing::TempDir dir;
  MakeRecord(dir.path());
  const auto r = testing::RunTubescope({"calibrate", (dir / "rec").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 7 views per pair are fewer than the 10 a "good" camera needs: marginal, and it says why.
  EXPECT_NE(r.out.find("VERDICT: marginal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cam3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  why: camera cam0: 7 views used (want >= 10)"), std::string::npos)
      << r.out;
  const fs::path results = dir / "rec" / "results";
  const Calibration cal = Calibration::Load(results / "calibration.yaml");
  EXPECT_EQ(cal.cameras.size(), 4u);
  ASSERT_EQ(cal.pairs.size(), 2u);
  EXPECT_NEAR(cal.pairs[1].baseline_mm, 200., 1.0);
  EXPECT_EQ(cal.pairs[0].P2.cols, 4);
  const std::string html = testing::ReadFile(results / "calibration" / "report.html");
  EXPECT_NE(html.find("coverage_cam0.png"), std::string::npos);
  for (const char* f : {"coverage_cam0.png", "coverage_cam3.png", "error_histogram.png"}) {
    EXPECT_GT(fs::file_size(results / "calibration" / f), 1000u) << f;
  }
  auto db = Database::Open(results / "tubescope.db");
  const auto row = CalibrationStore(*db).LatestCalibration();
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->verdict, Verdict::kMarginal);
  EXPECT_EQ(row->yaml_checksum, FileChecksum(results / "calibration.yaml"));
  // The run stores the complete calibration options.
  const RunStore runs(*db);
  EXPECT_NE(runs.Runs().at(0).info.options_json.find("\"outlier_floor_px\""), std::string::npos);
  EXPECT_NE(runs.Runs().at(0).info.options_json.find("\"world_agreement_good_deg\""),
            std::string::npos);
  EXPECT_NE(row->quality_json.find("views used (want >= 10)"), std::string::npos);
  EXPECT_NE(row->quality_json.find("\"epipolar_rms_px\""), std::string::npos);
  EXPECT_NE(row->inputs_json.find("calibration/stereo/A/000_cam0.png"), std::string::npos);
  ASSERT_EQ(runs.Runs().size(), 1u);
  EXPECT_EQ(runs.Runs()[0].status, RunStatus::kFinished);
  // info now reports the calibration.
  const auto info = testing::RunTubescope({"info", (dir / "rec").string()});
  EXPECT_NE(info.out.find("calibration.yaml present"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("1 calibrations"), std::string::npos) << info.out;
}

TEST(CalibrateCli, MissingWorldImageFailsOnOneLine) {
  testing::TempDir dir;
  MakeRecord(dir.path());
  fs::remove(dir / "rec" / "calibration" / "world" / "cam1.png");
  const auto r = testing::RunTubescope({"calibrate", (dir / "rec").string()});
  EXPECT_EQ(r.exit_code, 1);
  const std::string last = r.err.substr(r.err.rfind("tubescope: error:"));
  EXPECT_NE(last.find("calibration/world/cam1.png"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << last;
  auto db = Database::Open(dir / "rec" / "results" / "tubescope.db");
  EXPECT_EQ(RunStore(*db).Runs().at(0).status, RunStatus::kFailed);
}

// `tubescope demo` as a newcomer runs it: its calibration is marginal (8 views per pair, for
// speed) and it says why and what a real calibration needs.
TEST(Demo, ExplainsItsCalibrationVerdict) {
  testing::TempDir dir;
  const auto r = testing::RunTubescope({"demo", "--out", (dir / "demo").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("VERDICT: marginal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("why: camera cam0: 8 views used (want >= 10)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the demo renders only 8 calibration views per pair, to stay quick"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("A real calibration wants at least 10 views per camera"), std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(dir / "demo" / "results" / "diameters.csv"));
}

}  // namespace
}  // namespace tubescope
