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
// Before the disturbance the estimate is 0.43 mm off (docs/analysis.md): guarded here at
// 0.6 mm; stagger_accuracy_test.cc (ctest -L accuracy) holds the 0.3 mm bar for it.
TEST(StaggerCorrection, NoShiftBeforeTheDisturbance) { EXPECT_LT(ShiftError("disturbed", 1), 0.6); }

TEST(StaggerCorrection, ReportsWhenNoSliceHasPoints) {
  const StaggerResult r =
      EstimateStagger({}, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0., -1., 0.));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no slice"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
