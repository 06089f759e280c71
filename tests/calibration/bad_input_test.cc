// Calibration of a small simulated record (quarter-size images) with damaged inputs: each
// fault is reported naming the file, and the record is never modified.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/simulate_record.h"
#include "acquisition/sim/true_calibration.h"
#include "calibration/record_calibration.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

// One small record per test binary, copied for each test.
const fs::path& SmallRecord() {
  static testing::TempDir* dir = nullptr;
  static fs::path record;
  if (!dir) {
    dir = new testing::TempDir;
    sim::SimConfig c = sim::Preset("default");
    c.frames = 1;
    c.views_per_pair = 7;
    sim::ScaleImages(&c, 0.5);
    record = dir->path() / "rec";
    sim::SimulateRecord(c, record, dir->path() / "rec.truth");
  }
  return record;
}

class BadCalibrationInput : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_ / "rec";
    testing::CopyTree(SmallRecord(), root_);
  }
  // Calibrates; returns the error message ("" on success).
  std::string Calibrate(CalibrationSummary* run = nullptr) {
    const auto before = testing::ChecksumTree(root_, "results");
    std::string msg;
    try {
      CalibrationSummary r = CalibrateRecord(TestRecord::Open(root_));
      if (run) *run = r;
    } catch (const Error& e) {
      msg = e.what();
    }
    EXPECT_EQ(testing::ChecksumTree(root_, "results"), before) << "inputs modified";
    return msg;
  }
  testing::TempDir dir_;
  fs::path root_;
};

TEST_F(BadCalibrationInput, IntactRecordCalibrates) {
  CalibrationSummary run;
  EXPECT_EQ(Calibrate(&run), "");
  EXPECT_EQ(run.calibration.cameras.size(), 4u);
  EXPECT_TRUE(run.warnings.empty());
}

TEST_F(BadCalibrationInput, MissingImageDropsTheViewWithAWarning) {
  fs::remove(root_ / "calibration/stereo/A/003_cam1.png");
  CalibrationSummary run;
  ASSERT_EQ(Calibrate(&run), "");
  ASSERT_FALSE(run.warnings.empty());
  EXPECT_NE(run.warnings[0].find("A/003"), std::string::npos) << run.warnings[0];
  EXPECT_NE(run.warnings[0].find("cam1"), std::string::npos) << run.warnings[0];
  EXPECT_EQ(run.pairs[0].views_used, 7);  // 6 stereo views + the world view
}

TEST_F(BadCalibrationInput, TooFewViewsNamesThePairFolder) {
  for (const char* f : {"001_cam2.png", "002_cam2.png"}) {
    ASSERT_TRUE(fs::remove(root_ / "calibration/stereo/B" / f)) << f;
  }
  const std::string msg = Calibrate();
  EXPECT_NE(msg.find("calibration/stereo/B"), std::string::npos) << msg;
  EXPECT_NE(msg.find("need at least 6"), std::string::npos) << msg;
}

TEST_F(BadCalibrationInput, NoBoardInAWorldImageNamesTheFile) {
  cv::imwrite((root_ / "calibration/world/cam2.png").string(),
              cv::Mat(600, 800, CV_8U, cv::Scalar(90)));
  const std::string msg = Calibrate();
  EXPECT_NE(msg.find("calibration/world/cam2.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no world board"), std::string::npos) << msg;
}

TEST_F(BadCalibrationInput, MissingWorldImageNamesTheFile) {
  fs::remove(root_ / "calibration/world/cam3.png");
  const std::string msg = Calibrate();
  EXPECT_NE(msg.find("calibration/world/cam3.png"), std::string::npos) << msg;
}

TEST_F(BadCalibrationInput, ImagesOfDifferentSizesNameBothFiles) {
  const fs::path f = root_ / "calibration/stereo/A/004_cam0.png";
  cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE), big;
  cv::resize(img, big, {}, 1.25, 1.25);
  cv::imwrite(f.string(), big);
  const std::string msg = Calibrate();
  EXPECT_NE(msg.find("004_cam0.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("same size"), std::string::npos) << msg;
}

TEST_F(BadCalibrationInput, UnreadableImageNamesTheFile) {
  testing::WriteFile(root_ / "calibration/stereo/B/005_cam3.png", "not a png");
  const std::string msg = Calibrate();
  EXPECT_NE(msg.find("005_cam3.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a PNG, JPEG or PNM"), std::string::npos) << msg;
}

TEST_F(BadCalibrationInput, BlankStereoViewIsRejectedWithAReason) {
  cv::imwrite((root_ / "calibration/stereo/A/002_cam0.png").string(),
              cv::Mat(600, 800, CV_8U, cv::Scalar(128)));
  CalibrationSummary run;
  ASSERT_EQ(Calibrate(&run), "");
  bool found = false;
  for (const ViewStatus& v : run.cameras[0].views) {
    if (v.view == "A/002") {
      found = true;
      EXPECT_EQ(v.state, ViewStatus::State::kRejected);
      EXPECT_NE(v.reason.find("board not found"), std::string::npos) << v.reason;
    }
  }
  EXPECT_TRUE(found);
}

// calibration.yaml is checked when loaded: matrix shapes and types, finite values, rigid
// poses, sane image sizes, pairs naming known cameras; the error names the file and key.
TEST(CalibrationYaml, IsCheckedWhenLoaded) {
  const sim::SimRig rig(sim::Preset("default"));
  const Calibration good = sim::TrueCalibration(rig);
  testing::TempDir dir;
  const fs::path file = dir / "calibration.yaml";
  auto error = [&](const Calibration& c) -> std::string {
    c.Save(file);
    try {
      Calibration::Load(file);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error(good), "");
  const Calibration back = Calibration::Load(file);
  EXPECT_TRUE(back.pairs[0].T_right_left.isApprox(good.pairs[0].T_right_left, 1e-12));
  Calibration c = good;
  c.cameras[1].K = cv::Mat::eye(2, 3, CV_64F);
  EXPECT_NE(error(c).find("key 'cameras[1].K': expected a 3x3 matrix, found 2x3"),
            std::string::npos)
      << error(c);
  c = good;
  c.cameras[0].K = good.cameras[0].K.clone();
  c.cameras[0].K.at<double>(0, 2) = std::nan("");
  EXPECT_NE(error(c).find("key 'cameras[0].K': expected finite numbers"), std::string::npos)
      << error(c);
  c = good;
  c.cameras[2].T_world_cam.linear() *= 1.1;
  EXPECT_NE(error(c).find("key 'cameras[2].T_world_cam': expected a rigid motion"),
            std::string::npos)
      << error(c);
  c = good;
  c.cameras[0].image_size = cv::Size(100000, 100000);
  EXPECT_NE(error(c).find("key 'cameras[0].image_size'"), std::string::npos) << error(c);
  c = good;
  c.pairs[1].right = "cam9";
  EXPECT_NE(error(c).find("key 'pairs[1].right': pair B names camera 'cam9'"), std::string::npos)
      << error(c);
  EXPECT_NE(error(c).find(file.string()), std::string::npos);
}

TEST(CalibrationOptions, ListEveryFieldAndNameBadValues) {
  EXPECT_TRUE(options::ListsEveryField<DetectionOptions>());
  EXPECT_TRUE(options::ListsEveryField<IntrinsicsOptions>());
  EXPECT_TRUE(options::ListsEveryField<QualityThresholds>());
  EXPECT_TRUE(options::ListsEveryField<CalibrateOptions>());
  CalibrateOptions o;
  EXPECT_NO_THROW(o.Check());
  o.thresholds.stereo_rms_marginal_px = 0.1;  // below the good threshold
  try {
    o.Check();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "thresholds.stereo_rms_marginal_px") << e.what();
  }
  o = {};
  o.intrinsics.min_views = 1;
  EXPECT_THROW(o.Check(), OptionError);
}

}  // namespace
}  // namespace tubescope
