// `train-stagger --like REC` end to end on a processed record: training and held-out records are
// simulated with REC's cameras, processed, trained on and tabled; the model's rig is REC's, so
// `process --stagger learned` accepts REC; a rerun reuses the work folder; a work folder made
// for other draws is refused, not mixed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/processing/stagger_rig.h"
#include "calibration/calibration.h"
#include "core/record/test_record.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

TEST(StaggerLikeCli, TrainsOnRecordsSimulatedLikeTheRecordAndTablesTheHeldOutDraws) {
  testing::TempDir tmp;
  const fs::path rec = tmp / "rec";
  testing::CopyThreeFrameRecordCalibrated(rec);
  const fs::path model = tmp / "m.pt";
  const std::vector<std::string> args = {"train-stagger",
                                         "--like",
                                         rec.string(),
                                         "--out",
                                         model.string(),
                                         "--like-records",
                                         "1",
                                         "--like-validation",
                                         "1",
                                         "--like-frames",
                                         "2",
                                         "--epochs",
                                         "1",
                                         "--steps",
                                         "2",
                                         "--batch",
                                         "2"};
  auto r = testing::RunTubescope(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("specimen axis from rig.yaml's base_point_world"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("held-out draws of"), std::string::npos) << r.out;
  EXPECT_TRUE(
      fs::is_regular_file(tmp / "m.like" / "train-00" / "results" / "clouds" / "000001_B.pcd"));
  EXPECT_TRUE(fs::is_regular_file(tmp / "m.like" / "validation-00.truth" / "truth.yaml"));

  std::ifstream in(tmp / "m.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& rows = j.at("like").at("validation");
  ASSERT_EQ(rows.size(), 2u);  // the held-out record and the pooled row
  EXPECT_EQ(rows[0].at("frames").get<int>(), 2);
  // The held-out record was knocked (1-6 mm) and its own geometric fit found the knock: the
  // record is the rig it claims, its truth the shift it was rendered with.
  EXPECT_GE(rows[0].at("max_shift_mm").get<double>(), 1.);
  EXPECT_LT(rows[0].at("geometric_max_mm").get<double>(), 0.3) << rows.dump();
  EXPECT_EQ(j.at("records").size(), 1u);

  // The model is for this record's rig: the guard of `process --stagger learned` accepts it.
  const TestRecord record = TestRecord::Open(rec);
  EXPECT_NO_THROW(CheckStaggerModelCoversRig(model, record.rig(),
                                             Calibration::Load(record.calibration_yaml_path())));

  // A rerun renders nothing again.
  r = testing::RunTubescope(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("2 of 2 records reused"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("render:"), std::string::npos) << r.out;

  // Other draws (frames) in the same work folder: refused, naming it.
  std::vector<std::string> other = args;
  other[10] = "3";  // --like-frames
  r = testing::RunTubescope(other);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("m.like: expected a work folder made for"), std::string::npos) << r.err;

  // Neither --records nor --like: a usage error.
  r = testing::RunTubescope({"train-stagger", "--out", model.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--records or --like"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tubescope
