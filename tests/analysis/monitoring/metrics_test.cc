// Stage 8's metrics against the laser: matching by time and height, per section and pooled.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/monitoring/metrics.h"

namespace tubescope {
namespace {

TEST(Metrics, MatchesByTimeAndHeight) {
  const std::vector<LaserReading> laser = {
      {0., 150., 200., 2}, {0., 450., 200., 3}, {60.2, 150., 201., 4}, {60.2, 450., 202., 5}};
  const std::vector<FrameTime> frames = {{0, 0.}, {1, 60.}, {2, 120.}};
  std::vector<Measurement> ms = {
      {0, 150., 200.5, Method::kCorrected, Estimator::kMesh, {}},
      {1, 150., 200.0, Method::kCorrected, Estimator::kMesh, {}},
      {2, 150., 203.0, Method::kCorrected, Estimator::kMesh, {}},  // no laser at 120 s
      {0, 450., 201.0, Method::kCorrected, Estimator::kMesh, {}},
  };
  EXPECT_EQ(ReferenceAt(laser, 60., 150.).value(), 201.);
  EXPECT_FALSE(ReferenceAt(laser, 62., 150.));
  EXPECT_FALSE(ReferenceAt(laser, 60., 300.));
  const auto m = CompareWithReference(ms, frames, laser);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].height_mm, 150.);
  EXPECT_EQ(m[0].matched, 2);
  EXPECT_EQ(m[0].unmatched, 1);
  EXPECT_DOUBLE_EQ(m[0].max_abs_mm, 1.0);
  EXPECT_DOUBLE_EQ(m[0].mae_mm, 0.75);
  EXPECT_DOUBLE_EQ(m[0].rmse_mm, std::sqrt((0.25 + 1.) / 2.));
  EXPECT_NEAR(m[0].mre_percent, 100. * (0.5 / 200. + 1. / 201.) / 2., 1e-12);
  const auto pooled = PoolMetrics(ms, frames, laser);
  ASSERT_EQ(pooled.size(), 1u);
  EXPECT_EQ(pooled[0].matched, 3);
  EXPECT_DOUBLE_EQ(pooled[0].mae_mm, (0.5 + 1. + 1.) / 3.);
}

}  // namespace
}  // namespace tubescope
