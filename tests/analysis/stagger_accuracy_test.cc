// Accuracy bar of the stagger correction (ctest -L accuracy).
#include "tests/analysis/stagger_helpers.h"

namespace tubescope {
namespace {

using testing::ShiftError;

// The bar (estimated shift within 0.3 mm of the true one) on the frame before the
// disturbance, where it is not met yet (0.43 mm; docs/analysis.md). Run with
// `ctest -L accuracy`.
TEST(StaggerAccuracy, NoShiftFrameWithinBar) { EXPECT_LT(ShiftError("disturbed", 1), 0.3); }

}  // namespace
}  // namespace tubescope
