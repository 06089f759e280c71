// Filters against PCL's own unit-test numbers on bun0.pcd (tests/data/clouds/SOURCE.md):
// VoxelGrid leaf 0.02 -> 103 points; StatisticalOutlierRemoval meanK 50, stddev 1.0 -> 352.
#include "analysis/cloud_filters.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "analysis/cloud_io.h"

namespace tubescope {
namespace {

const std::filesystem::path kBun0 =
    std::filesystem::path(TUBESCOPE_TEST_DATA_DIR) / "clouds" / "bun0.pcd";

TEST(CloudFilters, VoxelGridMatchesPcl) {
  ASSERT_TRUE(std::filesystem::exists(kBun0)) << "no " << kBun0;
  const auto pts = LoadCloud(kBun0);
  ASSERT_EQ(pts.size(), 397u);
  const FilterResult r = FilterCloud(pts, {0.02, 0, 1.0});
  EXPECT_EQ(r.after_voxel, 103u);
  EXPECT_EQ(r.points.size(), 103u);
}

TEST(CloudFilters, StatisticalOutlierRemovalMatchesPcl) {
  ASSERT_TRUE(std::filesystem::exists(kBun0)) << "no " << kBun0;
  const FilterResult r = FilterCloud(LoadCloud(kBun0), {0., 50, 1.0});
  EXPECT_EQ(r.after_sor, 352u);
  EXPECT_NEAR(r.points.back().x(), -0.034667, 1e-5);
  EXPECT_NEAR(r.points.back().y(), 0.15131, 1e-5);
}

}  // namespace
}  // namespace tubescope
