// The mesh width's laser-line crossing windows: a crossing seen all round pins its model with
// the window's own points and is not flagged; one the pairs leave a gap at is estimated from a
// wider window, with a larger variance, and flagged; one with no points near it at all says its
// sigma part was not estimated.
#include "analysis/pipeline/internal/crossing_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tubescope::internal {
namespace {

// A cylinder of radius 100 mm along Y, points every 2 mm around and along, radial noise
// 0.05 mm, none at arcs between -gap_mm and gap_hi_mm (default gap_mm) of the +X crossing.
std::vector<Eigen::Vector3f> Tube(double gap_mm, double gap_hi_mm = -1.) {
  if (gap_hi_mm < 0.) gap_hi_mm = gap_mm;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0., 0.05);
  std::vector<Eigen::Vector3f> pts;
  const double R = 100.;
  for (double h = 100.; h <= 200.; h += 2.) {
    for (double arc = -M_PI * R; arc < M_PI * R; arc += 2.) {
      if (arc > -gap_mm && arc < gap_hi_mm) continue;
      const double r = R + noise(rng), a = arc / R;
      pts.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(h),
                       static_cast<float>(r * std::sin(a)));
    }
  }
  return pts;
}

const std::string kPair = "A";

std::vector<const std::string*> Labels(std::size_t n) { return {n, &kPair}; }

const WindowShape kShape{7.5, 7.5, 100., false};

TEST(CrossingWindow, ASeenCrossingIsPinnedByItsOwnPoints) {
  const auto pts = Tube(0.);
  const Window w = CrossingWindow(pts, Labels(pts.size()), 150., 1, kShape);
  EXPECT_EQ(w.widened, 1.);
  EXPECT_EQ(w.n, w.own_points);
  EXPECT_GE(w.n, kShape.MinPoints());
  EXPECT_NEAR(w.factor, 1. / static_cast<double>(w.n), 0.5 / static_cast<double>(w.n));
  EXPECT_NEAR(std::sqrt(w.scatter_variance), 0.05, 0.01);
  EXPECT_EQ(CrossingFlag(w, CrossingWindow(pts, Labels(pts.size()), 150., -1, kShape), kShape), "");
}

TEST(CrossingWindow, AGapAtTheCrossingWidensTheWindowAndIsFlagged) {
  const auto full = Tube(0.), gap = Tube(7.);
  const Window seen = CrossingWindow(full, Labels(full.size()), 150., 1, kShape);
  const Window w = CrossingWindow(gap, Labels(gap.size()), 150., 1, kShape);
  EXPECT_LT(w.own_points, kShape.MinPoints());
  EXPECT_GE(w.widened, 2.);
  EXPECT_GE(w.n, kShape.MinPoints());
  EXPECT_GT(w.factor, 0.);
  EXPECT_NEAR(std::sqrt(w.scatter_variance), 0.05, 0.01);
  const Window other = CrossingWindow(gap, Labels(gap.size()), 150., -1, kShape);
  const std::string flag = CrossingFlag(w, other, kShape);
  EXPECT_NE(flag.find("+X laser-line crossing: "), std::string::npos) << flag;
  EXPECT_NE(flag.find("sigma from ±15 mm"), std::string::npos) << flag;
  EXPECT_EQ(flag.find("-X"), std::string::npos) << flag;
}

TEST(CrossingWindow, PointsOnOneSideOfTheCrossingExtrapolateWithMoreVariance) {
  const auto full = Tube(0.), one_sided = Tube(20., 2.);  // seen from +2 mm of arc on only
  const Window seen = CrossingWindow(full, Labels(full.size()), 150., 1, kShape);
  const Window w = CrossingWindow(one_sided, Labels(one_sided.size()), 150., 1, kShape);
  EXPECT_EQ(w.widened, 1.);
  // Each point weighs less at the crossing it is extrapolated to than in a window around it.
  EXPECT_NEAR(seen.factor * static_cast<double>(seen.n), 1., 0.01);
  EXPECT_GT(w.factor * static_cast<double>(w.n), 1.5);
}

TEST(CrossingWindow, NoPointsNearTheCrossingSaysItsSigmaIsNotEstimated) {
  const auto pts = Tube(80.);  // nothing within ±80 mm: beyond ×8 of the 7.5 mm window
  const Window w = CrossingWindow(pts, Labels(pts.size()), 150., 1, kShape);
  EXPECT_EQ(w.factor, 0.);
  const std::string flag = CrossingFlag(w, w, kShape);
  EXPECT_NE(flag.find("+X laser-line crossing: 0 points"), std::string::npos) << flag;
  EXPECT_NE(flag.find("its sigma part not estimated"), std::string::npos) << flag;
}

}  // namespace
}  // namespace tubescope::internal
