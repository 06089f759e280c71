// Stagger correction on rendered frames whose pair B was moved after calibration (the
// calibration used is the exact one from before the move).
#include "tests/analysis/stagger/stagger_helpers.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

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

StaggerResult Estimate(const sim::SimRig& rig, const PairPoints& p, const StaggerOptions& o,
                       const std::optional<StaggerStart>& start = std::nullopt) {
  return EstimateStagger(p.a, p.b, rig.rig().specimen.base_point_world, rig.rig().specimen.up_world,
                         o, {}, start);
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
  const StaggerResult started = Estimate(rig, p, {}, frame.solution);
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

// Each point's sigma as a fit weight. Half of pair B's arc pushed 0.3 mm outwards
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
  const StaggerResult weighted = EstimateStagger(p.a, p.b, base, up, {}, {sigma_a, sigma_b});
  ASSERT_TRUE(plain.ok && weighted.ok);
  const Eigen::Vector3d t(truth.x(), 0., truth.z());
  std::printf("half of B's arc biased 0.3 mm: shift error %.4f mm unweighted, %.4f mm weighted\n",
              (plain.shift - t).norm(), (weighted.shift - t).norm());
  EXPECT_GT((plain.shift - t).norm(), 0.05);
  EXPECT_LT((weighted.shift - t).norm(), 0.25 * (plain.shift - t).norm());
}

// The shift's sigma (fit_covariance) on points whose errors are correlated along the
// surface over more than a slice, as a stereo cloud's are (subsets overlap; a speckle's
// bias is shared by its neighbours): exact points of a shifted frame given white noise (0.02
// mm) and a smooth radial error field (0.03 mm; white noise on a ~1 mm grid of arc length x
// height blurred by a Gaussian of 4 mm, drawn anew for each pair and each trial). Taking each
// slice's arcs as independent clusters (the 8 mm slices tile the band) makes the 2-sigma
// interval cover too few of the errors; clustering 4 neighbouring slices covers about what a
// normal error should (95 %; 160 components, so +-2 %). Measured when written: 83.8 % and
// 91.2 %.
TEST(StaggerCorrection, ShiftSigmaCoversErrorsCorrelatedAcrossSlices) {
  const sim::SimRig rig(sim::Preset("disturbed"));
  const Eigen::Vector3d truth = rig.ShiftAt(11, "cam2");
  const PairPoints exact = ExactPoints(rig, 11);
  const Eigen::Vector3d base = rig.rig().specimen.base_point_world;
  const Eigen::Vector3d up = rig.rig().specimen.up_world.normalized();
  std::mt19937 rng(19);
  std::normal_distribution<double> white(0., 0.02);
  cv::RNG field_rng(19);
  auto noisy = [&](const std::vector<Eigen::Vector3f>& pts) {
    // The field on angle (0.01 rad, ~1 mm of arc) x height (1 mm, 0-1000 mm).
    cv::Mat field(1000, 700, CV_64F);
    field_rng.fill(field, cv::RNG::NORMAL, 0., 1.);
    cv::GaussianBlur(field, field, cv::Size(0, 0), 4.);
    cv::Scalar mean, sd;
    cv::meanStdDev(field, mean, sd);
    field *= 0.03 / sd[0];
    std::vector<Eigen::Vector3f> out;
    for (const Eigen::Vector3f& q : pts) {
      Eigen::Vector3d d = q.cast<double>() - base;
      const double h = d.dot(up);
      d -= h * up;
      const int row = std::clamp(static_cast<int>(h), 0, field.rows - 1);
      const int col =
          std::clamp(static_cast<int>(100. * (std::atan2(d.z(), d.x()) + M_PI)), 0, field.cols - 1);
      out.push_back(q + ((field.at<double>(row, col) + white(rng)) * d.normalized()).cast<float>());
    }
    return out;
  };
  const Eigen::Vector2d t(truth.x(), truth.z());
  int within[2] = {0, 0}, n = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const std::vector<Eigen::Vector3f> a = noisy(exact.a), b = noisy(exact.b);
    for (int k = 0; k < 2; ++k) {
      StaggerOptions o;
      o.covariance_cluster_slices = k == 0 ? 1 : 4;
      const StaggerResult r = EstimateStagger(a, b, base, up, o);
      ASSERT_TRUE(r.ok) << r.message;
      const Eigen::Vector2d e = Eigen::Vector2d(r.shift.x(), r.shift.z()) - t;
      for (int c = 0; c < 2; ++c)
        within[k] += std::abs(e[c]) <= 2. * std::sqrt(r.fit_covariance(c, c));
    }
    n += 2;
  }
  const double one = 100. * within[0] / n, four = 100. * within[1] / n;
  std::printf(
      "errors correlated over ~4 mm: %.1f %% of the shifts' components within 2 sigma "
      "with each slice a cluster, %.1f %% with 4 slices a cluster\n",
      one, four);
  EXPECT_LT(one, 87.);
  EXPECT_GE(four, 88.);
  EXPECT_LE(four, 99.);
}

TEST(StaggerCorrection, ReportsWhenNoSliceHasPoints) {
  const StaggerResult r =
      EstimateStagger({}, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0., -1., 0.));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no slice"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
