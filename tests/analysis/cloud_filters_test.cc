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
  const FilterResult r = FilterCloud(pts, {.voxel_mm = 0.02, .outlier = "none"});
  EXPECT_EQ(r.after_voxel, 103u);
  EXPECT_EQ(r.points.size(), 103u);
}

TEST(CloudFilters, StatisticalOutlierRemovalMatchesPcl) {
  ASSERT_TRUE(std::filesystem::exists(kBun0)) << "no " << kBun0;
  const FilterResult r =
      FilterCloud(LoadCloud(kBun0), {.voxel_mm = 0., .outlier = "sor", .sor_neighbours = 50});
  EXPECT_EQ(r.after_sor, 352u);
  EXPECT_NEAR(r.points.back().x(), -0.034667, 1e-5);
  EXPECT_NEAR(r.points.back().y(), 0.15131, 1e-5);
}

// The grid test: a surface sampled at the voxel size keeps every point (edges included), stray
// points off it go.
TEST(CloudFilters, GridOutlierTestDropsStrayPointsOnly) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) pts.emplace_back(1.5f * i + 0.7f, 1.5f * j + 0.7f, 10.3f);
  }
  const std::vector<Eigen::Vector3f> strays = {
      {20.f, 20.f, 30.f}, {60.f, 40.f, 4.f}, {200.f, 0.f, 10.f}, {20.3f, 20.2f, 30.4f}};
  pts.insert(pts.end(), strays.begin(), strays.end());
  const FilterResult r = FilterCloud(pts, {.voxel_mm = 1.5});
  EXPECT_EQ(r.after_voxel, 10000u + 3u);  // the two close strays share a voxel
  EXPECT_EQ(r.after_sor, 10000u);
  for (const Eigen::Vector3f& p : r.points) EXPECT_FLOAT_EQ(p.z(), 10.3f);
}

}  // namespace
}  // namespace tubescope
