// Private to analysis/ .cc files (includes PCL): conversions between our Eigen point vectors
// and PCL clouds, and the voxel grid both the filters and the mesher use.
#pragma once

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <Eigen/Core>

#include <vector>

namespace tubescope::internal {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3f>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return cloud;
}

inline std::vector<Eigen::Vector3f> FromPcl(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud) points.emplace_back(p.x, p.y, p.z);
  return points;
}

// One point per occupied voxel (centroid); leaf <= 0 or an empty cloud: unchanged.
inline pcl::PointCloud<pcl::PointXYZ>::Ptr VoxelDownsample(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double leaf_mm) {
  if (leaf_mm <= 0. || cloud->empty()) return cloud;
  pcl::PointCloud<pcl::PointXYZ>::Ptr down(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const float leaf = static_cast<float>(leaf_mm);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(cloud);
  grid.filter(*down);
  return down;
}

}  // namespace tubescope::internal
