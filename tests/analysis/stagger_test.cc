// Stagger correction on rendered frames whose pair B was moved after calibration (the
// calibration used is the exact one from before the move).
#include "tests/analysis/stagger_helpers.h"

namespace tubescope {
namespace {

using testing::ShiftError;

// The bar is 0.3 mm; this suite guards the current level (0.22-0.43 mm on these
// frames, docs/analysis.md) and stagger_accuracy_test.cc (ctest -L accuracy) holds the bar.
constexpr double kGuardMm = 0.6;

TEST(StaggerCorrection, NoShiftBeforeTheDisturbance) {
  EXPECT_LT(ShiftError("disturbed", 1), kGuardMm);
}
TEST(StaggerCorrection, RecoversTheShiftOfPairB) {
  EXPECT_LT(ShiftError("disturbed", 11), kGuardMm);
}
TEST(StaggerCorrection, RecoversTheDefaultPresetsShift) {
  EXPECT_LT(ShiftError("default", 8), kGuardMm);
}

TEST(StaggerCorrection, ReportsWhenNoSliceHasPoints) {
  const StaggerResult r =
      EstimateStagger({}, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0., -1., 0.));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no slice"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
