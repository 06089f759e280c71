// Stagger correction on rendered frames whose pair B was moved after calibration (the
// calibration used is the exact one from before the move).
#include "tests/analysis/stagger_helpers.h"

namespace tubescope {
namespace {

using testing::ExpectShift;

TEST(StaggerCorrection, NoShiftBeforeTheDisturbance) { ExpectShift("disturbed", 1, 0.6); }
TEST(StaggerCorrection, RecoversTheShiftOfPairB) { ExpectShift("disturbed", 11, 0.6); }
TEST(StaggerCorrection, RecoversTheDefaultPresetsShift) { ExpectShift("default", 8, 0.6); }

TEST(StaggerCorrection, ReportsWhenNoSliceHasPoints) {
  const StaggerResult r =
      EstimateStagger({}, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d(0., -1., 0.));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no slice"), std::string::npos);
}

}  // namespace
}  // namespace tubescope
