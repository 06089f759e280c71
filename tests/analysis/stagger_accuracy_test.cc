// Accuracy bar of the stagger correction (ctest -L accuracy).
#include "tests/analysis/stagger_helpers.h"

namespace tubescope {
namespace {

using testing::ShiftError;

// The bar (estimated shift within 0.3 mm of the true one). Not met yet on every
// frame: run with `ctest -L accuracy`.
TEST(StaggerAccuracy, DisturbedLastFrameWithinBar) {
  EXPECT_LT(ShiftError("disturbed", 11), 0.3);
}
TEST(StaggerAccuracy, DefaultFrameWithinBar) { EXPECT_LT(ShiftError("default", 8), 0.3); }

}  // namespace
}  // namespace tubescope
