#include "analysis/cloud_filters.h"

#include <pcl/filters/statistical_outlier_removal.h>

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>
#include "analysis/pcl_cloud.h"

namespace tubescope {

void FilterOptions::Check() const {
  options::ExpectNonNegative("voxel_mm", voxel_mm);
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
  if (o.sor_neighbours > 0 && cloud->size() > static_cast<std::size_t>(o.sor_neighbours)) {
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
