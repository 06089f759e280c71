// Filters against PCL's own unit-test numbers on bun0.pcd (tests/data/clouds/SOURCE.md):
// VoxelGrid leaf 0.02 -> 103 points; StatisticalOutlierRemoval meanK 50, stddev 1.0 -> 352.
// Our voxel grid (voxel_index.h) against pcl::VoxelGrid's centroids on the same cloud (their
// sum and the point of largest x, printed by a program calling PCL 1.13).
#include "analysis/cloud/cloud_filters.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "analysis/cloud/cloud_io.h"
#include "analysis/cloud/voxel_index.h"

namespace tubescope {
namespace {

const std::filesystem::path kBun0 =
    std::filesystem::path(TUBESCOPE_TEST_DATA_DIR) / "clouds" / "bun0.pcd";

TEST(CloudFilters, VoxelGridMatchesPcl) {
  ASSERT_TRUE(std::filesystem::exists(kBun0)) << "no " << kBun0;
  const auto pts = LoadCloud(kBun0);
  ASSERT_EQ(pts.size(), 397u);
  const FilterResult r = FilterCloud(pts, {.voxel_mm = 0.02, .outlier = OutlierTest::kNone});
  EXPECT_EQ(r.after_voxel, 103u);
  ASSERT_EQ(r.points.size(), 103u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3f max_x = r.points[0];
  for (const Eigen::Vector3f& p : r.points) {
    sum += p.cast<double>();
    if (p.x() > max_x.x()) max_x = p;
  }
  EXPECT_NEAR(sum.x(), -3.055399, 1e-5);
  EXPECT_NEAR(sum.y(), 10.687813, 1e-5);
  EXPECT_NEAR(sum.z(), 2.681842, 1e-5);
  EXPECT_NEAR(max_x.x(), 0.055233, 1e-6);
  EXPECT_NEAR(max_x.y(), 0.050670, 1e-6);
  EXPECT_NEAR(max_x.z(), 0.018898, 1e-6);
}

// Cells on both sides of 0, far more than reserved (the table grows), each found again.
TEST(VoxelIndex, NumbersCellsInTheOrderSeenAndFindsThemAfterGrowing) {
  VoxelIndex index(1.5, 4);
  std::vector<Eigen::Vector3i> cells;
  for (int i = -20; i < 20; ++i) {
    for (int j = -20; j < 20; ++j) cells.emplace_back(i, j, (i * 7 + j * 3) % 11 - 5);
  }
  for (std::size_t n = 0; n < cells.size(); ++n) {
    ASSERT_EQ(index.FindOrAdd(cells[n]), static_cast<int>(n));
  }
  EXPECT_EQ(index.size(), cells.size());
  for (std::size_t n = 0; n < cells.size(); ++n) {
    EXPECT_EQ(index.Find(cells[n]), static_cast<int>(n));
    EXPECT_EQ(index.FindOrAdd(cells[n]), static_cast<int>(n));
  }
  EXPECT_EQ(index.Find(Eigen::Vector3i(0, 0, 100)), -1);
  EXPECT_EQ(index.Cell(Eigen::Vector3f(-0.1f, 1.6f, -1.5f)), Eigen::Vector3i(-1, 1, -1));
}

TEST(CloudFilters, StatisticalOutlierRemovalMatchesPcl) {
  ASSERT_TRUE(std::filesystem::exists(kBun0)) << "no " << kBun0;
  const FilterResult r = FilterCloud(
      LoadCloud(kBun0), {.voxel_mm = 0., .outlier = OutlierTest::kSor, .sor_neighbours = 50});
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

namespace tubescope {
namespace {

// Each point's sigma travels through the filters: a voxel's centroid of n points gets
// sqrt(sum sigma^2) / n, the grid outlier test keeps each kept point's own.
TEST(CloudFilters, SigmasTravelWithThePoints) {
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> sigma;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      // Two points in each 1 mm voxel of a plane, sigmas 0.3 and 0.4 (centroid: 0.25).
      pts.emplace_back(i + 0.2f, j + 0.5f, 0.5f), sigma.push_back(0.3f);
      pts.emplace_back(i + 0.7f, j + 0.5f, 0.5f), sigma.push_back(0.4f);
    }
  }
  pts.emplace_back(100.5f, 100.5f, 100.5f), sigma.push_back(9.f);  // a stray point
  FilterOptions o;
  o.voxel_mm = 1.;
  const FilterResult r = FilterCloud(pts, o, sigma);
  ASSERT_EQ(r.points.size(), 400u);  // the stray one is gone
  ASSERT_EQ(r.sigma.size(), r.points.size());
  for (float s : r.sigma) EXPECT_NEAR(s, 0.25f, 1e-6f);
  EXPECT_TRUE(FilterCloud(pts, o).sigma.empty());
  o.outlier = OutlierTest::kSor;
  EXPECT_TRUE(FilterCloud(pts, o, sigma).sigma.empty());  // new points: no sigma
}

}  // namespace
}  // namespace tubescope
