#include "analysis/cloud_filters.h"

#include <pcl/filters/statistical_outlier_removal.h>

#include <pcl/point_types.h>

#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include "analysis/pcl_cloud.h"

namespace tubescope {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

std::uint64_t VoxelKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kBias = 1 << 20;  // +-1 km at 1 mm voxels
  return (static_cast<std::uint64_t>(x + kBias) << 42) |
         (static_cast<std::uint64_t>(y + kBias) << 21) | static_cast<std::uint64_t>(z + kBias);
}

// Keeps the points with at least `min_neighbours` other points in the 27 cells of `cell_mm`
// around them.
Cloud::Ptr GridOutlierRemoval(const Cloud::Ptr& cloud, double cell_mm, int min_neighbours) {
  const float inv = static_cast<float>(1. / cell_mm);
  std::vector<std::array<std::int64_t, 3>> cell(cloud->size());
  std::unordered_map<std::uint64_t, int> count;
  count.reserve(cloud->size() * 2);
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const pcl::PointXYZ& p = (*cloud)[i];
    cell[i] = {static_cast<std::int64_t>(std::floor(p.x * inv)),
               static_cast<std::int64_t>(std::floor(p.y * inv)),
               static_cast<std::int64_t>(std::floor(p.z * inv))};
    ++count[VoxelKey(cell[i][0], cell[i][1], cell[i][2])];
  }
  Cloud::Ptr kept(new Cloud);
  kept->reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    int n = -1;  // not itself
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = count.find(VoxelKey(cell[i][0] + dx, cell[i][1] + dy, cell[i][2] + dz));
          if (it != count.end()) n += it->second;
        }
      }
    }
    if (n >= min_neighbours) kept->push_back((*cloud)[i]);
  }
  return kept;
}

}  // namespace

void FilterOptions::Check() const {
  options::ExpectNonNegative("voxel_mm", voxel_mm);
  options::Expect(outlier == "grid" || outlier == "sor" || outlier == "none", "outlier", outlier,
                  "grid, sor or none");
  options::ExpectInRange("grid_min_neighbours", grid_min_neighbours, 0, 26 * 8);
  options::ExpectInRange("sor_neighbours", sor_neighbours, 0, 1000);
  options::ExpectPositive("sor_stddev", sor_stddev);
  options::ExpectNonNegative("smooth_radius_mm", smooth_radius_mm);
}

FilterResult FilterCloud(const std::vector<Eigen::Vector3f>& points, const FilterOptions& o) {
  FilterResult r;
  r.input = points.size();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud =
      internal::VoxelDownsample(internal::ToPcl(points), o.voxel_mm);
  r.after_voxel = cloud->size();
  if (o.outlier == "grid") {
    cloud = GridOutlierRemoval(cloud, o.voxel_mm > 0. ? o.voxel_mm : 1.5, o.grid_min_neighbours);
  } else if (o.outlier == "sor" && o.sor_neighbours > 0 &&
             cloud->size() > static_cast<std::size_t>(o.sor_neighbours)) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr kept(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(cloud);
    sor.setMeanK(o.sor_neighbours);
    sor.setStddevMulThresh(o.sor_stddev);
    sor.filter(*kept);
    cloud = kept;
  }
  r.after_sor = cloud->size();
  if (o.smooth_radius_mm > 0. && !cloud->empty()) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr smooth(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointXYZ> mls;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    mls.setInputCloud(cloud);
    mls.setSearchMethod(tree);
    mls.setPolynomialOrder(2);
    mls.setSearchRadius(o.smooth_radius_mm);
    mls.process(*smooth);
    cloud = smooth;
  }
  r.after_smoothing = cloud->size();
  r.points.reserve(cloud->size());
  for (const auto& p : *cloud) r.points.emplace_back(p.x, p.y, p.z);
  return r;
}

}  // namespace tubescope
