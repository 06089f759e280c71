// Stagger correction on rendered frames whose pair B was moved after calibration (the
// calibration used is the exact one from before the move).
#include "tests/analysis/stagger_helpers.h"

namespace tubescope {
namespace {

using testing::ShiftError;

// The bar: the estimated shift within 0.3 mm of the true one.
constexpr double kBarMm = 0.3;

TEST(StaggerCorrection, RecoversTheShiftOfPairB) { EXPECT_LT(ShiftError("disturbed", 11), kBarMm); }
TEST(StaggerCorrection, RecoversTheDefaultPresetsShift) {
  EXPECT_LT(ShiftError("default", 8), kBarMm);
}
TEST(StaggerCorrection, NoShiftBeforeTheDisturbance) {
  EXPECT_LT(ShiftError("disturbed", 1), kBarMm);
}

// Noiseless points: the exact surface hits of every pixel (every 3rd row and column) of each
// pair's left camera, moved the way a pre-shift calibration reconstructs them (by -shift).
// With the ovalization term the estimate is exact; plain circles (paper 002's model) are
// biased by the loaded tube's 0.4 mm ovalization.
StaggerResult EstimateOnExactPoints(const sim::SimRig& rig, int frame, bool ovalization) {
  sim::Scene scene = rig.FrameScene(frame);
  const auto cams = rig.CamerasAt(frame);
  std::vector<Eigen::Vector3f> pts[2];
  for (int p = 0; p < 2; ++p) {
    const sim::SimCamera& cam = cams[rig.rig().pairs[p].left];
    const Eigen::Vector3d shift = rig.ShiftAt(frame, cam.id);
    for (int y = 0; y < cam.intrinsics.height; y += 3) {
      for (int x = 0; x < cam.intrinsics.width; x += 3) {
        const sim::Ray ray{cam.center_world(),
                           cam.T_world_cam.linear() * cam.intrinsics.PixelRay({1. * x, 1. * y})};
        const sim::Hit h = scene.Cast(ray, 1e-3);
        if (h.object == sim::Hit::Object::kSpecimen) {
          pts[p].push_back((h.point - shift).cast<float>());
        }
      }
    }
  }
  StaggerOptions o;
  o.ovalization = ovalization;
  return EstimateStagger(pts[0], pts[1], rig.rig().specimen.base_point_world,
                         rig.rig().specimen.up_world, o);
}

TEST(StaggerCorrection, ExactOnNoiselessOvalizedSections) {
  const sim::SimRig rig(sim::Preset("disturbed"));
  const Eigen::Vector3d truth = rig.ShiftAt(11, "cam2");
  const StaggerResult oval = EstimateOnExactPoints(rig, 11, true);
  const StaggerResult circles = EstimateOnExactPoints(rig, 11, false);
  ASSERT_TRUE(oval.ok && circles.ok);
  const double e_oval = (oval.shift - Eigen::Vector3d(truth.x(), 0., truth.z())).norm();
  const double e_circles = (circles.shift - Eigen::Vector3d(truth.x(), 0., truth.z())).norm();
  std::printf(
      "exact points, frame 11: error %.4f mm with the ovalization term, %.3f mm with "
      "circles\n",
      e_oval, e_circles);
  EXPECT_LT(e_oval, 0.01);
  EXPECT_GT(e_circles, 0.2);
}

TEST(StaggerCorrection, ReportsWhenNoSliceHasPoints) {
  const StaggerResult r =
      EstimateStagger({}, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0., -1., 0.));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no slice"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
