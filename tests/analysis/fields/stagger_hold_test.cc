// The stagger shift a field applies: an unmoved rig's scattering estimates leave the reference's
// shift in place, a knock starts a new hold at once, and after it the hold applies the mean of
// its frames' estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/fields/stagger_hold.h"

namespace tubescope {
namespace {

constexpr double kHoldMm = 0.15;

// Frames 0-9 of pair B: the true shift (0, 0) until frame 5, then (3.2, -2.4) (a knock), each
// estimate off by a scatter of up to 0.06 mm; then a small knock of 0.4 mm at frame 8.
std::vector<Eigen::Vector2d> Estimates() {
  const double scatter[10][2] = {{0.02, -0.01}, {-0.04, 0.02}, {0.05, 0.},    {-0.01, -0.03},
                                 {0.03, 0.04},  {-0.05, 0.01}, {0.04, -0.02}, {-0.02, 0.03},
                                 {0.01, 0.},    {-0.03, -0.02}};
  std::vector<Eigen::Vector2d> out;
  for (int f = 0; f < 10; ++f) {
    Eigen::Vector2d truth = f < 5 ? Eigen::Vector2d(0., 0.) : Eigen::Vector2d(3.2, -2.4);
    if (f >= 8) truth.x() += 0.4;
    out.push_back(truth + Eigen::Vector2d(scatter[f][0], scatter[f][1]));
  }
  return out;
}

std::vector<std::vector<AppliedShift>> Hold(double hold_mm) {
  std::vector<std::vector<AppliedShift>> out;
  std::vector<AppliedShift> previous;
  for (const Eigen::Vector2d& e : Estimates()) {
    const int frame = static_cast<int>(out.size());
    previous = HoldShifts({{"B", e}}, frame, previous, 0, hold_mm);
    out.push_back(previous);
  }
  return out;
}

TEST(StaggerHold, KeepsTheReferenceShiftWhileTheRigIsUnmoved) {
  const auto applied = Hold(kHoldMm);
  const std::vector<Eigen::Vector2d> est = Estimates();
  for (int f = 0; f < 5; ++f) {
    ASSERT_EQ(applied[f].size(), 1u);
    EXPECT_EQ(applied[f][0].x_mm, est[0].x()) << "frame " << f;
    EXPECT_EQ(applied[f][0].z_mm, est[0].y()) << "frame " << f;
    EXPECT_EQ(applied[f][0].since_frame, 0);
    EXPECT_EQ(applied[f][0].frames, f + 1);
  }
}

TEST(StaggerHold, StartsANewHoldAtAKnockAndAveragesItsFrames) {
  const auto applied = Hold(kHoldMm);
  const std::vector<Eigen::Vector2d> est = Estimates();
  EXPECT_EQ(applied[5][0].since_frame, 5);
  EXPECT_EQ(applied[5][0].x_mm, est[5].x());
  const Eigen::Vector2d mean = (est[5] + est[6] + est[7]) / 3.;
  EXPECT_NEAR(applied[7][0].x_mm, mean.x(), 1e-12);
  EXPECT_NEAR(applied[7][0].z_mm, mean.y(), 1e-12);
  EXPECT_EQ(applied[7][0].frames, 3);
  // Closer to the truth than the frame's own estimate.
  EXPECT_LT(std::abs(applied[7][0].x_mm - 3.2), std::abs(est[7].x() - 3.2) + 1e-12);
  // A knock well beyond the estimates' scatter, however small, is a move.
  EXPECT_EQ(applied[8][0].since_frame, 8);
  EXPECT_NEAR(applied[9][0].x_mm, (est[8].x() + est[9].x()) / 2., 1e-12);
}

TEST(StaggerHold, WithoutAHoldEveryFrameAppliesItsOwnEstimate) {
  const auto applied = Hold(0.);
  const std::vector<Eigen::Vector2d> est = Estimates();
  for (int f = 0; f < 10; ++f) {
    EXPECT_EQ(applied[f][0].x_mm, est[f].x());
    EXPECT_EQ(applied[f][0].since_frame, f);
  }
}

TEST(StaggerHold, APairWithoutAnEstimateAppliesNone) {
  const std::vector<AppliedShift> before{{"B", 1., 2., 0, 4}};
  const auto applied = HoldShifts({{"C", {0.5, 0.5}}}, 4, before, 0, kHoldMm);
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(applied[0].pair, "C");
  EXPECT_EQ(applied[0].since_frame, 4);
  EXPECT_TRUE(ShiftsOf(applied).count("B") == 0);
}

}  // namespace
}  // namespace tubescope
