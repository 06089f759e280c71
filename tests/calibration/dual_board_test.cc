// The dual-circle fiducial board (seed 001): rendered by the simulator as the world board, both
// patterns are found; with either pattern hidden behind an object the other alone still gives
// the camera's pose by PnP; and the world frame of a pair comes from the points both cameras see.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "acquisition/sim/render.h"
#include "acquisition/sim/rig_family.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/simulate_record.h"
#include "calibration/board_detection.h"
#include "calibration/geometric_calibration.h"
#include "calibration/record_calibration.h"
#include "core/record/board_layout.h"
#include "core/record/pose.h"
#include "core/record/rig.h"
#include "core/record/test_record.h"
#include "registration/view_registration.h"
#include "tests/calibration/sim_truth.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

// Covers the pattern's points (and a margin) in the image with a flat grey object.
cv::Mat Hide(const cv::Mat& image, const sim::SimCamera& cam, const Board& board, int pattern) {
  const std::vector<Eigen::Vector3d> pts = BoardPoints(board);
  const int n = PatternPointCount(board);
  std::vector<cv::Point> px;
  for (int k = pattern * n; k < (pattern + 1) * n; ++k) {
    const Eigen::Vector2d p = cam.ProjectWorld(pts[static_cast<std::size_t>(k)]);
    px.emplace_back(static_cast<int>(p.x()), static_cast<int>(p.y()));
  }
  std::vector<cv::Point> hull;
  cv::convexHull(px, hull);
  cv::Mat out = image.clone();
  cv::fillConvexPoly(out, hull, cv::Scalar(128));
  cv::Rect box = cv::boundingRect(hull);
  box -= cv::Point(25, 25);
  box += cv::Size(50, 50);
  cv::rectangle(out, box, cv::Scalar(128), cv::FILLED);
  return out;
}

TEST(DualBoard, EitherPatternAloneGivesThePose) {
  sim::SimConfig config = sim::Preset("default");
  config.world_board = Board{BoardType::kDualCircles, 4, 11, 25., 0.};
  const sim::SimRig rig(config);
  const sim::Scene scene = rig.CalibrationScene(rig.WorldTarget());
  const Board& board = config.world_board;
  for (std::size_t c = 0; c < 2; ++c) {  // the two cameras of pair A
    const sim::SimCamera& cam = rig.cameras()[c];
    const sim::RayGrid grid(cam.intrinsics, 2);
    const cv::Mat image = sim::Render(scene, cam, grid, sim::RenderOptions{});
    cv::Mat K, D(1, 5, CV_64F);
    cv::eigen2cv(cam.intrinsics.K(), K);
    for (int k = 0; k < 5; ++k) D.at<double>(k) = cam.intrinsics.dist[static_cast<std::size_t>(k)];
    for (int hidden : {-1, 0, 1}) {
      const cv::Mat seen = hidden < 0 ? image : Hide(image, cam, board, hidden);
      const Detection d = DetectBoard(seen, board);
      ASSERT_TRUE(d.ok) << cam.id << " hidden " << hidden << ": " << d.message;
      EXPECT_EQ(d.patterns_found, hidden < 0 ? 2 : 1) << cam.id << " " << d.message;
      EXPECT_EQ(static_cast<int>(d.points.size()), (hidden < 0 ? 2 : 1) * 44);
      // Points where the camera truly sees them (the ids name the right pattern).
      double worst_px = 0.;
      const std::vector<Eigen::Vector3d> truth = BoardPoints(board);
      for (std::size_t k = 0; k < d.points.size(); ++k) {
        const Eigen::Vector2d p = cam.ProjectWorld(truth[static_cast<std::size_t>(d.point_ids[k])]);
        worst_px = std::max(worst_px, std::hypot(p.x() - d.points[k].x, p.y() - d.points[k].y));
      }
      const BoardPose pose =
          PoseFromBoard({"world", DetectedObjectPoints(d, board), d.points}, K, D);
      const PoseDelta delta = PoseDifference(pose.T_world_cam, cam.T_world_cam);
      const double mm = delta.millimetres, deg = delta.degrees;
      std::printf(
          "%s, %s: %zu points (worst %.2f px off), PnP %.3f px, pose error %.2f mm, "
          "%.3f deg\n",
          cam.id.c_str(),
          hidden < 0    ? "both patterns"
          : hidden == 0 ? "white pattern hidden"
                        : "black pattern hidden",
          d.points.size(), worst_px, pose.rms_px, mm, deg);
      EXPECT_LT(worst_px, 0.5);
      EXPECT_LT(deg, 0.02);
      EXPECT_LT(mm, 0.5);
    }
  }
}

TEST(DualBoard, RecordCalibrationWithOnePatternHiddenFromOneCamera) {
  // A whole record calibrated with the dual board as world board; in cam2's world image the
  // white-on-black pattern is covered, so pair B's world frame comes from the black pattern
  // (the points both its cameras see) and cam2's PnP from its one pattern.
  testing::TempDir dir;
  sim::SimConfig config = sim::Preset("dual-board");
  config.frames = 1;
  sim::SimulateRecord(config, dir / "rec", dir / "truth");
  const sim::SimRig rig(config);
  const auto world_png = dir / "rec" / "calibration" / "world" / "cam2.png";
  const cv::Mat image = cv::imread(world_png.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  cv::imwrite(world_png.string(), Hide(image, rig.cameras()[2], config.world_board, 0));
  const CalibrationSummary run = CalibrateRecord(TestRecord::Open(dir / "rec"));
  const testing::Truth truth = testing::ReadTruth(dir / "truth");
  for (const CameraCalibration& c : run.calibration.cameras) {
    const PoseDelta delta = PoseDifference(c.T_world_cam, truth.cameras.at(c.id).T_world_cam);
    const double mm = delta.millimetres, deg = delta.degrees;
    std::printf("dual board, %s: pose error %.3f mm, %.4f deg\n", c.id.c_str(), mm, deg);
    EXPECT_LT(mm, 0.5) << c.id;
    EXPECT_LT(deg, 0.05) << c.id;
  }
  EXPECT_EQ(run.verdict, Verdict::kGood);
}

// The camera-frame XYZ image of the board plane (z = 0 in the world = board frame), exact.
cv::Mat PlaneXyz(const sim::SimCamera& cam) {
  cv::Mat xyz(cam.intrinsics.height, cam.intrinsics.width, CV_32FC3,
              cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  const Eigen::Isometry3d T_cam_world = cam.T_world_cam.inverse();
  const Eigen::Vector3d n = T_cam_world.linear().col(2), o = T_cam_world.translation();
  for (int y = 0; y < xyz.rows; ++y) {
    for (int x = 0; x < xyz.cols; ++x) {
      const Eigen::Vector3d d = cam.intrinsics.PixelRay({x, y});
      const double t = n.dot(o) / n.dot(d);
      if (t > 0.) xyz.at<cv::Vec3f>(y, x) = cv::Vec3f(d.x() * t, d.y() * t, d.z() * t);
    }
  }
  return xyz;
}

TEST(DualBoard, ViewPosesFromTheBoardInTheirXyzImages) {
  // seed 001's use of the board: every view's initial pose is the board's pose in it, found
  // from the 3D points of its circles (no intrinsics). Four simulated cameras look at it.
  sim::SimConfig config = sim::Preset("dual-board");
  const sim::SimRig rig(config);
  const sim::Scene scene = rig.CalibrationScene(rig.WorldTarget());
  std::vector<ViewImage> views;
  for (const sim::SimCamera& cam : rig.cameras()) {
    const sim::RayGrid grid(cam.intrinsics, 2);
    views.push_back({cam.id, sim::Render(scene, cam, grid, sim::RenderOptions{}), PlaneXyz(cam)});
  }
  views[2].image = Hide(views[2].image, rig.cameras()[2], config.world_board, 1);
  const BoardInView b = BoardPoseFromXyz(views[2].image, views[2].xyz, config.world_board);
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_EQ(b.points, 44);  // one pattern
  ViewRegistrationOptions o;
  o.board = config.world_board;
  o.refine = false;
  const ViewRegistration r = RegisterViews(views, o);
  for (std::size_t v = 0; v < views.size(); ++v) {
    const PoseDelta delta = PoseDifference(r.T_model_view[v], rig.cameras()[v].T_world_cam);
    const double mm = delta.millimetres, deg = delta.degrees;
    std::printf("%s: board pose from %d points (fit %.3f mm): error %.3f mm, %.4f deg\n",
                views[v].name.c_str(), r.boards[v].points, r.boards[v].rms_mm, mm, deg);
    EXPECT_TRUE(r.boards[v].ok);
    EXPECT_LT(mm, 0.2) << views[v].name;  // exact XYZ here: detection and fit only
    EXPECT_LT(deg, 0.01) << views[v].name;
  }
}

TEST(DualBoard, RigYamlAndCommonPoints) {
  Detection a, b;
  a.points = {{1, 1}, {2, 2}, {3, 3}};
  a.point_ids = {0, 1, 50};
  b.points = {{5, 5}, {6, 6}};
  b.point_ids = {50, 1};
  KeepCommonPoints(&a, &b);
  ASSERT_EQ(a.point_ids, (std::vector<int>{1, 50}));
  ASSERT_EQ(b.point_ids, (std::vector<int>{50, 1}));
  Board board{BoardType::kDualCircles, 4, 11, 25., 0.};
  EXPECT_NEAR(DualOffsetMm(board), 9 * 25. + 25., 1e-9);
  EXPECT_EQ(BoardPoints(board).size(), 88u);
  EXPECT_EQ(ToString(BoardType::kDualCircles), "dual_circles");
}

}  // namespace
}  // namespace tubescope

namespace tubescope {
namespace {

// A circle-grid world board seen at ~55° by a camera whose view behind the board is a speckled
// specimen and wall (drawn rig 1003's camera cam3): the dots around the board do not spoil the
// grid search.
TEST(CircleGrid, FoundBeforeASpeckledBackgroundAtAStrongAngle) {
  const sim::SimConfig config = sim::DrawnRig(1003);
  ASSERT_EQ(config.world_board.type, BoardType::kCirclesAsymmetric);
  const sim::SimRig rig(config);
  const sim::Scene scene = rig.CalibrationScene(rig.WorldTarget());
  const sim::SimCamera& cam = rig.cameras()[3];
  const cv::Mat image = sim::Render(scene, cam, sim::RayGrid(cam.intrinsics, 2), {});
  const Detection d = DetectBoard(image, config.world_board);
  ASSERT_TRUE(d.ok) << d.message;
  ASSERT_EQ(d.points.size(), static_cast<std::size_t>(PatternPointCount(config.world_board)));
  const std::vector<Eigen::Vector3d> truth = BoardPoints(config.world_board);
  double worst_px = 0.;
  for (std::size_t k = 0; k < d.points.size(); ++k) {
    const Eigen::Vector2d p = cam.ProjectWorld(truth[static_cast<std::size_t>(d.point_ids[k])]);
    worst_px = std::max(worst_px, std::hypot(d.points[k].x - p.x(), d.points[k].y - p.y()));
  }
  std::printf("%zu centres, worst %.3f px from the truth\n", d.points.size(), worst_px);
  EXPECT_LT(worst_px, 0.5);
}

// Drawn rig 1005's stereo view `view` of pair A seen by cam0, rendered without its noise,
// vignetting and exposure, and the stereo board detected in it: found, with every centre.
void ExpectFoundInView1005(std::size_t view) {
  const sim::SimConfig config = sim::DrawnRig(1005);
  ASSERT_EQ(config.board.type, BoardType::kCirclesAsymmetric);
  const sim::SimRig rig(config);
  const sim::Scene scene = rig.CalibrationScene(rig.StereoTargets(0).at(view));
  const sim::SimCamera& cam = rig.cameras()[0];
  const cv::Mat image = sim::Render(scene, cam, sim::RayGrid(cam.intrinsics, 2), {});
  const Detection d = DetectBoard(image, config.board);
  ASSERT_TRUE(d.ok) << d.message;
  EXPECT_EQ(d.points.size(), static_cast<std::size_t>(PatternPointCount(config.board)));
}

// View 0: a grey circle board before a wall speckled with dots of its own size and brightness.
TEST(CircleGrid, FoundBeforeAWallOfDotsLikeItsOwn) { ExpectFoundInView1005(0); }

// View 2: the lamp's spot lights the wall beside the board as brightly as Otsu's split of the
// image puts the board, and the board's dots are wider than the closing disc that joins its
// white.
TEST(CircleGrid, FoundBesideALampsSpotOnTheWall) { ExpectFoundInView1005(2); }

}  // namespace
}  // namespace tubescope
