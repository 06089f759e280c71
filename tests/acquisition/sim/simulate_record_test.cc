// End to end: a simulated record follows the spec, is deterministic, keeps its truth outside,
// and never overwrites an existing folder.
#include "acquisition/sim/simulate_record.h"
#include "acquisition/sim/sim_config.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/record/test_record.h"
#include "core/util/error.h"
#include "tests/testing/temp_dir.h"

namespace tubescope::sim {
namespace {

namespace fs = std::filesystem;

// A small but complete record: quarter-size images keep the test fast.
SimConfig Small(std::uint64_t seed) {
  SimConfig c = Preset("default");
  c.frames = 3;
  c.views_per_pair = 2;
  c.shift_from_frame = 2;
  c.seed = seed;
  ScaleImages(&c, 0.25);
  return c;
}

TEST(SimulateRecord, WritesACompleteRecordWithTruthBeside) {
  testing::TempDir dir;
  std::size_t last_done = 0, calls = 0;
  const auto result =
      SimulateRecord(Small(5), dir / "rec", DefaultTruthDir(dir / "rec"), [&](const Progress& p) {
        EXPECT_EQ(p.stage, "render");
        EXPECT_GT(p.done, last_done);
        last_done = p.done;
        ++calls;
      });
  EXPECT_EQ(result.images, 2 * 2 * 2 + 4 + 3 * 4);
  EXPECT_EQ(calls, static_cast<std::size_t>(result.images));

  TestRecord r = TestRecord::Open(dir / "rec");
  EXPECT_EQ(r.rig().cameras.size(), 4u);
  EXPECT_EQ(r.StereoViews("A").size(), 2u);
  EXPECT_TRUE(r.StereoViews("B")[1].missing.empty());
  EXPECT_EQ(r.WorldViews().size(), 4u);
  const auto frames = r.Frames();
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_DOUBLE_EQ(frames[2].timestamp_s, 120.);
  EXPECT_TRUE(frames[2].missing.empty());
  const cv::Mat img = cv::imread(frames[1].images.at("cam3").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 400);
  const auto laser = r.LaserReadings();
  ASSERT_TRUE(laser.has_value());
  EXPECT_EQ(laser->size(), 3u * 2u);
  // Frame 0 is undeformed: the laser reads the true diameter (203.3) plus ~0.3 mm noise.
  EXPECT_NEAR((*laser)[0].diameter_mm, 203.3, 1.5);

  // Truth is beside the record, not inside it.
  EXPECT_TRUE(fs::exists(dir / "rec.truth" / "truth.yaml"));
  EXPECT_TRUE(fs::exists(dir / "rec.truth" / "diameters.csv"));
  for (auto& e : fs::recursive_directory_iterator(dir / "rec")) {
    EXPECT_EQ(e.path().filename().string().find("truth"), std::string::npos) << e.path();
    EXPECT_NE(e.path().filename().string().front(), '.') << "temporary file left: " << e.path();
  }
  cv::FileStorage truth((dir / "rec.truth" / "truth.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(truth.isOpened());
  EXPECT_EQ(truth["cameras"].size(), 4u);
  EXPECT_EQ(truth["frames"].size(), 3u);
  EXPECT_EQ(truth["stereo_views"].size(), 4u);
  cv::Mat shift;
  truth["frames"][2]["pair_shift_mm"]["B"] >> shift;
  EXPECT_NEAR(cv::norm(shift), 4.0, 1e-9);
  EXPECT_NEAR(static_cast<double>(truth["frames"][0]["sections"][0]["diameter_mm"]), 203.3, 1e-9);
}

TEST(SimulateRecord, SameSeedSameBytes) {
  testing::TempDir dir;
  SimConfig c = Small(9);
  c.frames = 2;
  c.views_per_pair = 1;
  SimulateRecord(c, dir / "a", dir / "a.truth");
  SimulateRecord(c, dir / "b", dir / "b.truth");
  c.seed = 10;
  SimulateRecord(c, dir / "c", dir / "c.truth");
  const auto a = testing::ChecksumTree(dir / "a");
  EXPECT_EQ(a, testing::ChecksumTree(dir / "b"));
  EXPECT_EQ(testing::ChecksumTree(dir / "a.truth"), testing::ChecksumTree(dir / "b.truth"));
  const auto other = testing::ChecksumTree(dir / "c");
  EXPECT_NE(a.at("frames/000001/cam0.png"), other.at("frames/000001/cam0.png"));
}

TEST(SimulateRecord, NeverOverwritesAnExistingFolder) {
  testing::TempDir dir;
  testing::WriteFile(dir / "rec" / "rig.yaml", "precious");
  try {
    SimulateRecord(Small(1), dir / "rec", dir / "rec.truth");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "rec").string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not empty"), std::string::npos);
  }
  EXPECT_EQ(testing::ReadFile(dir / "rec" / "rig.yaml"), "precious");
}

TEST(SimulatePresets, AllBuildAndUnknownNamesAreListed) {
  for (const std::string& name : PresetNames()) {
    EXPECT_NO_THROW(Preset(name)) << name;
  }
  EXPECT_DOUBLE_EQ(Preset("small-tube").nominal_diameter_mm, 159.);
  EXPECT_DOUBLE_EQ(Preset("large-tube").nominal_diameter_mm, 273.);
  EXPECT_EQ(Preset("circles-board").board.type, BoardType::kCirclesAsymmetric);
  const SimConfig hard = Preset("small-lowres");
  EXPECT_EQ(hard.intrinsics.width, 1200);
  EXPECT_EQ(hard.world_board.type, BoardType::kCirclesAsymmetric);
  EXPECT_GT(hard.render.defocus_sigma_px, 0.);
  const SimConfig five = Preset("default-5mp");
  EXPECT_EQ(five.intrinsics.width, 2448);
  EXPECT_EQ(five.intrinsics.height, 2048);
  EXPECT_NEAR(five.speckle_scale * five.intrinsics.fx, Preset("default").intrinsics.fx, 1e-9);
  try {
    Preset("huge");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'huge'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("small-tube"), std::string::npos);
  }
}

// The cache of rendered test records is keyed on every parameter (DescribeConfig), so the
// config's field list must be complete, and a changed parameter must change the key.
TEST(SimConfig, ListsEveryParameter) {
  EXPECT_TRUE(options::ListsEveryField<SimConfig>());
  EXPECT_TRUE(options::ListsEveryField<Deformation>());
  EXPECT_TRUE(options::ListsEveryField<PlacedCamera>());
  EXPECT_TRUE(options::ListsEveryField<Intrinsics>());
  EXPECT_TRUE(options::ListsEveryField<RenderOptions>());
  SimConfig a = Preset("default"), b = a;
  b.render.read_noise_dn += 0.5;
  EXPECT_NE(DescribeConfig(a), DescribeConfig(b));
  b = a;
  b.intrinsics.dist[4] = 0.01;
  EXPECT_NE(DescribeConfig(a), DescribeConfig(b));
  EXPECT_EQ(DescribeConfig(a), DescribeConfig(Preset("default")));
  EXPECT_NO_THROW(a.render.Check());
  a.render.supersampling = 0;
  EXPECT_THROW(a.render.Check(), OptionError);
}

}  // namespace
}  // namespace tubescope::sim
