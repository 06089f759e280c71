// The bias between two pairs' surfaces where their points overlap: pair 1's points sit a known
// distance outside pair 0's where their angular ranges meet, after a known stagger shift; the
// bias reads that distance after the correction and the shift's radial part added before it, and
// pairs whose points do not meet give no row.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fields/pair_bias.h"

namespace tubescope {
namespace {

constexpr double kR = 100.;

// Pair 0 from 0 to `end0` degrees, pair 1 from `start1` to 180, every 2 degrees and 5 mm from 0
// to 100 mm; pair 1's points `offset` mm further out, and moved by `shift` (specimen frame).
FrameField TwoPairs(double end0, double start1, double offset, const Eigen::Vector3d& shift) {
  FrameField f;
  f.frame = 4;
  for (int pair = 0; pair < 2; ++pair) {
    const double from = pair == 0 ? 0. : start1, to = pair == 0 ? end0 : 180.;
    for (double deg = from; deg <= to + 1e-9; deg += 2.) {
      for (double y = 0.; y <= 100.; y += 5.) {
        FieldPoint p;
        p.pair = pair;
        const double th = deg * M_PI / 180., r = kR + (pair == 1 ? offset : 0.);
        p.angle_deg = deg, p.y_ref = y;
        p.x_ref = kR * std::cos(th), p.z_ref = kR * std::sin(th);
        p.x = r * std::cos(th), p.y = y, p.z = r * std::sin(th);
        if (pair == 1) p.x += shift.x(), p.z += shift.z();
        f.points.push_back(p);
      }
    }
  }
  return f;
}

TEST(PairBias, ReadsTheOffsetAfterTheCorrectionAndTheShiftsBeforeIt) {
  // The shift's radial part in the overlap (80-100 degrees) is about its z component.
  const Eigen::Vector3d shift(0., 0., 0.5);
  const FrameField f = TwoPairs(100., 80., 0.05, shift);
  const std::vector<PairBiasRow> rows =
      MeasurePairBias(f, {"A", "B"}, {Eigen::Vector3d::Zero(), shift});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].pair, "B");
  EXPECT_EQ(rows[0].other, "A");
  EXPECT_EQ(rows[0].frame, 4);
  EXPECT_GT(rows[0].points, 100);  // 80-100 degrees, 21 heights
  // After: B's measured points are its shifted ones, about 0.05 + 0.5 sin(angle) outside A's.
  EXPECT_NEAR(rows[0].after_mm, 0.05 + 0.5, 0.01);
  // Before: the shift taken out, the offset alone.
  EXPECT_NEAR(rows[0].before_mm, 0.05, 1e-3);
  EXPECT_LT(rows[0].after_sd_mm, 0.01);
}

TEST(PairBias, PairsWhosePointsDoNotMeetGiveNoRow) {
  EXPECT_TRUE(
      MeasurePairBias(TwoPairs(60., 120., 0.05, Eigen::Vector3d::Zero()), {"A", "B"}, {}).empty());
}

}  // namespace
}  // namespace tubescope
