// Drift alarms (analysis/monitoring/rig_drift.h): moved since calibration (raised once, cleared
// once), jumps against the nearest earlier measured shot, shots measured out of order.
#include "analysis/monitoring/rig_drift.h"

#include <gtest/gtest.h>

namespace tubescope {
namespace {

TEST(DriftWatch, RaisesOnceWhenMovedAndOnEveryJump) {
  DriftWatch watch(1.);
  EXPECT_TRUE(watch.Observe(0, "B", {0.0, 0.0}).empty());
  EXPECT_TRUE(watch.Observe(1, "B", {0.3, -0.2}).empty());  // noise: within 1 mm
  const auto knocked = watch.Observe(2, "B", {3.2, -2.4});
  ASSERT_EQ(knocked.size(), 2u);
  EXPECT_NE(knocked[0].message.find("jumped 3.64 mm between frames 1 and 2"), std::string::npos)
      << knocked[0].message;
  EXPECT_TRUE(knocked[1].raised);
  EXPECT_NE(knocked[1].message.find("moved 4.00 mm since calibration at frame 2"),
            std::string::npos)
      << knocked[1].message;
  EXPECT_TRUE(watch.Observe(3, "B", {3.3, -2.4}).empty());  // still moved: not repeated
  const auto back = watch.Observe(4, "B", {0.2, 0.1});
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(back[0].raised);  // the jump back
  EXPECT_FALSE(back[1].raised);
  EXPECT_NE(back[1].message.find("back within 1 mm"), std::string::npos) << back[1].message;
  EXPECT_TRUE(watch.Observe(0, "C", {0.9, 0.0}).empty());  // pairs are watched apart
}

TEST(DriftWatch, ComparesWithTheNearestEarlierFrameWhenShotsComeOutOfOrder) {
  DriftWatch watch(1.);
  EXPECT_TRUE(watch.Observe(10, "B", {0.2, 0.0}).empty());
  EXPECT_TRUE(watch.Observe(12, "B", {0.4, 0.0}).empty());
  // Frame 11, back-filled after 12: against frame 10.
  const auto late = watch.Observe(11, "B", {-1.0, 0.0});
  ASSERT_EQ(late.size(), 1u);
  EXPECT_NE(late[0].message.find("between frames 10 and 11"), std::string::npos) << late[0].message;
  // The first frame seen has nothing earlier: only the moved test applies.
  DriftWatch fresh(2.);
  const auto first = fresh.Observe(5, "B", {2.5, 0.0});
  ASSERT_EQ(first.size(), 1u);
  EXPECT_NE(first[0].message.find("moved 2.50 mm"), std::string::npos) << first[0].message;
}

}  // namespace
}  // namespace tubescope
