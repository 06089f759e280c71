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
struct PairPoints {
  std::vector<Eigen::Vector3f> a, b;
};

PairPoints ExactPoints(const sim::SimRig& rig, int frame) {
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
  return {pts[0], pts[1]};
}

StaggerResult Estimate(const sim::SimRig& rig, const PairPoints& p, const StaggerOptions& o) {
  return EstimateStagger(p.a, p.b, rig.rig().specimen.base_point_world, rig.rig().specimen.up_world,
                         o);
}

StaggerResult EstimateOnExactPoints(const sim::SimRig& rig, int frame, bool ovalization) {
  StaggerOptions o;
  o.ovalization = ovalization;
  return Estimate(rig, ExactPoints(rig, frame), o);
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

// The calibration draws start each fit at the frame's own solution (one solve): on points
// moved a little, as a draw moves them, that gives what the whole fit from the arcs' centres
// gives.
TEST(StaggerCorrection, AStartAtTheFramesSolutionGivesTheWholeFitsAnswer) {
  const sim::SimRig rig(sim::Preset("disturbed"));
  PairPoints p = ExactPoints(rig, 11);
  const StaggerResult frame = Estimate(rig, p, {});
  ASSERT_TRUE(frame.ok);
  for (Eigen::Vector3f& q : p.b) q += Eigen::Vector3f(0.12f, 0.f, -0.05f);  // a "draw"
  const StaggerResult whole = Estimate(rig, p, {});
  StaggerOptions warm;
  warm.start = frame.solution;
  const StaggerResult started = Estimate(rig, p, warm);
  ASSERT_TRUE(whole.ok && started.ok);
  std::printf(
      "moved by (0.12, -0.05) mm: whole fit (%+.4f, %+.4f), from the frame's solution "
      "(%+.4f, %+.4f) mm from the frame's shift; oval (%+.4f, %+.4f) and (%+.4f, %+.4f) mm\n",
      whole.shift.x() - frame.shift.x(), whole.shift.z() - frame.shift.z(),
      started.shift.x() - frame.shift.x(), started.shift.z() - frame.shift.z(),
      whole.solution.oval.x(), whole.solution.oval.y(), started.solution.oval.x(),
      started.solution.oval.y());
  EXPECT_NEAR((whole.shift - frame.shift).x(), -0.12, 0.01);
  // Measured when written: 0.0015 mm apart, the oval terms 0.006 mm (the one solve ends at a
  // lower cost than the whole fit's last round, 12.90 against 13.69, which stops at once where
  // the previous round left it; why is not understood); a draw's spread is ~0.02 mm.
  EXPECT_LT((started.shift - whole.shift).norm(), 0.005);
  EXPECT_LT((started.solution.oval - whole.solution.oval).norm(), 0.02);
}

// Issue 18: each point's sigma as a fit weight. Half of pair B's arc pushed 0.3 mm outwards
// (a biased stretch of the arc) with a sigma ten times the rest: unweighted the shift follows
// the biased half, weighted (median sigma / sigma) it all but ignores it.
TEST(StaggerCorrection, SigmaWeightsDiscountPointsThatSayTheyArePoor) {
  const sim::SimRig rig(sim::Preset("disturbed"));
  const Eigen::Vector3d truth = rig.ShiftAt(11, "cam2");
  PairPoints p = ExactPoints(rig, 11);
  const Eigen::Vector3d base = rig.rig().specimen.base_point_world;
  const Eigen::Vector3d up = rig.rig().specimen.up_world.normalized();
  std::vector<float> sigma_a(p.a.size(), 0.02f), sigma_b(p.b.size(), 0.02f);
  double mean_x = 0.;
  for (const Eigen::Vector3f& q : p.b) mean_x += q.x();
  mean_x /= static_cast<double>(p.b.size());
  for (std::size_t i = 0; i < p.b.size(); ++i) {
    if (p.b[i].x() < mean_x) continue;
    Eigen::Vector3d r = p.b[i].cast<double>() - base;
    r -= r.dot(up) * up;
    p.b[i] += (0.3 * r.normalized()).cast<float>();
    sigma_b[i] = 0.2f;
  }
  const StaggerResult plain = Estimate(rig, p, {});
  const StaggerResult weighted = EstimateStagger(p.a, p.b, base, up, {}, {&sigma_a, &sigma_b});
  ASSERT_TRUE(plain.ok && weighted.ok);
  const Eigen::Vector3d t(truth.x(), 0., truth.z());
  std::printf("half of B's arc biased 0.3 mm: shift error %.4f mm unweighted, %.4f mm weighted\n",
              (plain.shift - t).norm(), (weighted.shift - t).norm());
  EXPECT_GT((plain.shift - t).norm(), 0.05);
  EXPECT_LT((weighted.shift - t).norm(), 0.25 * (plain.shift - t).norm());
}

TEST(StaggerCorrection, ReportsWhenNoSliceHasPoints) {
  const StaggerResult r =
      EstimateStagger({}, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0., -1., 0.));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no slice"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
