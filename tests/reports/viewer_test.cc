// `tubescope view` under Xvfb: the window opens on a processed record, renders the mesh,
// steps frames on key presses delivered through the interactor, picks a point where a click
// lands (height, angle, deviation agree with the synthetic bulge), and closes.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "analysis/fields/frame_field.h"
#include "reports/frame_meshes.h"
#include "reports/viewer.h"
#include "tests/reports/synthetic_record.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

// Pixels clearly red (the outward end of the map): B, G low, R high.
int CountRed(const cv::Mat& bgr, cv::Point* reddest = nullptr) {
  int n = 0, best = -1;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols * 8 / 10; ++x) {  // left of the scalar bar
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int redness = p[2] - (p[0] + p[1]) / 2;
      if (p[2] > 120 && redness > 80) ++n;
      if (reddest && redness > best) {
        best = redness;
        *reddest = {x, y};
      }
    }
  }
  return n;
}

// Three frames of a synthetic record whose 6 mm bulge at 150 mm faces the cameras (+Z: the
// front view looks at it).
std::filesystem::path BulgeRecord(const testing::TempDir& tmp) {
  testing::SyntheticRecordOptions so;
  so.frames = 3;
  so.final_bulge_mm = 6.;
  so.bulge_height_mm = 150.;
  so.bulge_angle_deg = 90.;
  return testing::MakeSyntheticRecord(tmp / "rec", so);
}

TEST(Viewer, StepsFramesPicksAndCloses) {
  testing::TempDir tmp;
  const TestRecord record = TestRecord::Open(BulgeRecord(tmp));
  auto store = Database::Open(record.database_path());
  const FrameMeshes meshes(record, *store);
  ASSERT_EQ(meshes.frames().size(), 3u);

  ViewerOptions vo;
  vo.width = 800;
  vo.height = 700;
  vo.sections_mm = {150., 450.};
  Viewer viewer(meshes, 0, vo);
  EXPECT_EQ(viewer.current(), 0u);
  EXPECT_TRUE(viewer.PressKey("f"));  // front view
  const cv::Mat first = viewer.Capture();
  ASSERT_EQ(first.cols, 800);
  ASSERT_EQ(first.rows, 700);
  const int red0 = CountRed(first);

  EXPECT_TRUE(viewer.PressKey("End"));
  EXPECT_EQ(viewer.current(), 2u);
  cv::Point at;
  const cv::Mat last = viewer.Capture();
  const int red2 = CountRed(last, &at);
  std::printf("red pixels: frame 0 %d, frame 2 %d; reddest at (%d, %d)\n", red0, red2, at.x, at.y);
  EXPECT_LT(red0, 50);   // no bulge in frame 0
  EXPECT_GT(red2, 500);  // a 6 mm bulge in frame 2, on the side facing the view
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/viewer.png", last);
  }

  // A click where the bulge is red picks the bulge.
  const ViewerPick pick = viewer.ClickAt(at.x, at.y);
  ASSERT_TRUE(pick.hit);
  std::printf("pick: height %.1f mm, angle %.1f deg, deviation %+.2f mm\n", pick.height_mm,
              pick.angle_deg, pick.deviation_mm);
  // On the bulge, and the deviation shown is the bulge's at the picked height and angle.
  EXPECT_NEAR(pick.height_mm, 150., 40.);
  EXPECT_NEAR(pick.angle_deg, 90., 30.);
  const double dh = (pick.height_mm - 150.) / 40., da = (pick.angle_deg - 90.) / 35.;
  EXPECT_NEAR(pick.deviation_mm, 6. * std::exp(-0.5 * (dh * dh + da * da)), 0.3);
  EXPECT_GT(pick.deviation_mm, 3.);
  // A click on the background picks nothing.
  EXPECT_FALSE(viewer.ClickAt(5, 350).hit);

  EXPECT_TRUE(viewer.PressKey("Left"));
  EXPECT_EQ(viewer.current(), 1u);
  EXPECT_TRUE(viewer.PressKey("Home"));
  EXPECT_EQ(viewer.current(), 0u);
  EXPECT_TRUE(viewer.PressKey("Left"));  // stays at the first frame
  EXPECT_EQ(viewer.current(), 0u);
  EXPECT_FALSE(viewer.PressKey("q"));
}

TEST(Viewer, CommandScreenshotAfterKeys) {
  testing::TempDir tmp;
  const auto dir = testing::MakeSyntheticRecord(tmp / "rec");
  const auto png = tmp / "view.png";
  const auto r = testing::RunTubescope(
      {"view", dir.string(), "--frame", "1", "--keys", "Right,f", "--screenshot", png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(frame 2)"), std::string::npos) << r.out;
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  EXPECT_GT(CountRed(img), 500);

  const auto bad = testing::RunTubescope({"view", dir.string(), "--frame", "7"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("frame 7 has no mesh"), std::string::npos) << bad.err;
}

// Pixels of the "not measured" grey (0.55): B, G, R all near 140.
int CountGrey(const cv::Mat& bgr) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols * 8 / 10; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - p[1]) < 12 && std::abs(p[1] - p[2]) < 12 && p[1] > 60 && p[1] < 200) ++n;
    }
  }
  return n;
}

// The field colourings: with a field whose hoop strain follows the last frame's bulge, `h`
// colours the bulge red and leaves the mesh away from the field's points grey; a frame without
// a field is all grey; `d` returns to the deviation; a pick reads the strain there.
TEST(Viewer, ColoursByAFramesFieldOnKeys) {
  testing::TempDir tmp;
  const TestRecord record = TestRecord::Open(BulgeRecord(tmp));
  auto store = Database::Open(record.database_path());
  const FrameMeshes meshes(record, *store);
  const TriangleMesh last = meshes.Load(2);
  FrameField field;
  field.frame = meshes.frames()[2].frame;
  for (std::size_t i = 0; i < last.vertices.size(); i += 7) {
    const Eigen::Vector3f& v = last.vertices[i];
    if (v.y() > 300.f) continue;  // the field covers the lower part only
    FieldPoint p;
    p.id = static_cast<int>(field.points.size());
    p.x_ref = p.x = v.x(), p.y_ref = p.y = v.y(), p.z_ref = p.z = v.z();
    p.e_hoop = 0.01 * last.deviation_mm[i] / 6.;  // 10 000 microstrain at the bulge's top
    p.e_axial = p.u_radial_mm = 0.;
    field.points.push_back(p);
  }
  const auto file = tmp / "field.field";
  WriteFieldFile(file, field);
  ViewerOptions vo;
  vo.width = 800;
  vo.height = 700;
  Viewer viewer(meshes, 2, vo, {{field.frame, file}});
  EXPECT_TRUE(viewer.PressKey("f"));
  const int red_deviation = CountRed(viewer.Capture());
  EXPECT_TRUE(viewer.PressKey("h"));
  EXPECT_EQ(viewer.quantity(), MeshQuantity::kHoopStrain);
  cv::Point at;
  const cv::Mat hoop = viewer.Capture();
  const int red = CountRed(hoop, &at), grey = CountGrey(hoop);
  std::printf("hoop strain colouring: %d red, %d grey pixels (deviation: %d red)\n", red, grey,
              red_deviation);
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/viewer_hoop.png", hoop);
  }
  EXPECT_GT(red, 500);
  EXPECT_GT(grey, 5000);  // the upper part has no field point
  const ViewerPick pick = viewer.ClickAt(at.x, at.y);
  ASSERT_TRUE(pick.hit);
  EXPECT_NEAR(pick.value, 1e4 * pick.deviation_mm / 6., 1500.);
  EXPECT_GT(pick.value, 5000.);
  EXPECT_TRUE(viewer.PressKey("Left"));  // frame 1: no field
  EXPECT_LT(CountRed(viewer.Capture()), 50);
  EXPECT_TRUE(viewer.PressKey("Right"));
  EXPECT_TRUE(viewer.PressKey("d"));
  EXPECT_EQ(CountRed(viewer.Capture()), red_deviation);
}

}  // namespace
}  // namespace tubescope
