#include "analysis/cloud/cloud_filters.h"

#include <pcl/filters/statistical_outlier_removal.h>

#include <pcl/point_types.h>

#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>
#include <algorithm>
#include <cmath>
#include <utility>
#include "analysis/cloud/pcl_cloud.h"
#include "analysis/cloud/voxel_index.h"

namespace tubescope {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// One point per occupied voxel: the centroid of its points (what PCL's VoxelGrid gives, in
// the order the voxels are first seen instead of PCL's sorted order), and with `sigma` (one per
// point, or empty) each centroid's sigma, sqrt(sum sigma^2) / n.
std::vector<Eigen::Vector3f> VoxelCentroids(const std::vector<Eigen::Vector3f>& points,
                                            double voxel_mm, std::span<const float> sigma,
                                            std::vector<float>& centroid_sigma) {
  VoxelIndex index(voxel_mm, points.size() / 4);  // stereo: ~4.5 points a voxel
  std::vector<Eigen::Vector3d> sum;
  std::vector<double> sum2;
  std::vector<int> count;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    const std::size_t v = static_cast<std::size_t>(index.FindOrAdd(index.Cell(p)));
    if (v == sum.size())
      sum.emplace_back(Eigen::Vector3d::Zero()), sum2.push_back(0.), count.push_back(0);
    sum[v] += p.cast<double>();
    if (!sigma.empty()) sum2[v] += static_cast<double>(sigma[i]) * sigma[i];
    ++count[v];
  }
  std::vector<Eigen::Vector3f> centroids(sum.size());
  for (std::size_t v = 0; v < sum.size(); ++v) centroids[v] = (sum[v] / count[v]).cast<float>();
  if (!sigma.empty()) {
    centroid_sigma.resize(sum.size());
    for (std::size_t v = 0; v < sum.size(); ++v) {
      centroid_sigma[v] = static_cast<float>(std::sqrt(sum2[v]) / count[v]);
    }
  }
  return centroids;
}

// The 26 cells around a cell, the 6 sharing a face first, then the 12 sharing an edge, then
// the 8 corners: a point on a surface has its first neighbours in the first few.
std::vector<Eigen::Vector3i> CellsAround() {
  std::vector<Eigen::Vector3i> around;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx || dy || dz) around.emplace_back(dx, dy, dz);
      }
    }
  }
  std::stable_sort(around.begin(), around.end(), [](const auto& a, const auto& b) {
    return a.cwiseAbs().sum() < b.cwiseAbs().sum();
  });
  return around;
}

// Which points have at least `min_neighbours` other points in the 27 cells of `cell_mm`
// around them. The count stops once it reaches `min_neighbours` (reading every cell made
// this 45 ms a pair).
std::vector<char> GridInliers(const std::vector<Eigen::Vector3f>& points, double cell_mm,
                              int min_neighbours) {
  static const std::vector<Eigen::Vector3i> kAround = CellsAround();
  VoxelIndex index(cell_mm, points.size());
  std::vector<int> voxel(points.size()), count;
  for (std::size_t i = 0; i < points.size(); ++i) {
    voxel[i] = index.FindOrAdd(index.Cell(points[i]));
    if (static_cast<std::size_t>(voxel[i]) == count.size()) count.push_back(0);
    ++count[voxel[i]];
  }
  std::vector<char> keep(index.size(), 0);
  for (std::size_t v = 0; v < index.size(); ++v) {
    int n = count[v] - 1;  // the others in its own cell
    for (std::size_t k = 0; k < kAround.size() && n < min_neighbours; ++k) {
      const int w = index.Find(index.cell(static_cast<int>(v)) + kAround[k]);
      if (w >= 0) n += count[w];
    }
    keep[v] = n >= min_neighbours;
  }
  std::vector<char> inlier(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) inlier[i] = keep[voxel[i]];
  return inlier;
}

// The elements of `v` where `keep` is set.
template <class T>
void KeepWhere(std::vector<T>& v, const std::vector<char>& keep) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (keep[i]) v[n++] = v[i];
  }
  v.resize(n);
}

}  // namespace

void FilterOptions::Check() const {
  options::ExpectNonNegative("voxel_mm", voxel_mm);
  options::ExpectInRange("grid_min_neighbours", grid_min_neighbours, 0, 26 * 8);
  options::ExpectInRange("sor_neighbours", sor_neighbours, 0, 1000);
  options::ExpectPositive("sor_stddev", sor_stddev);
  options::ExpectNonNegative("smooth_radius_mm", smooth_radius_mm);
}

FilterResult FilterCloud(const std::vector<Eigen::Vector3f>& points, const FilterOptions& o,
                         std::span<const float> sigma) {
  FilterResult r;
  r.input = points.size();
  if (sigma.size() != points.size()) sigma = {};
  const bool with_sigma = !sigma.empty();
  std::vector<float> sig = with_sigma && o.voxel_mm <= 0.
                               ? std::vector<float>(sigma.begin(), sigma.end())
                               : std::vector<float>();
  std::vector<Eigen::Vector3f> cloud =
      o.voxel_mm > 0. ? VoxelCentroids(points, o.voxel_mm, sigma, sig) : points;
  r.after_voxel = cloud.size();
  if (o.outlier == OutlierTest::kGrid) {
    const std::vector<char> keep =
        GridInliers(cloud, o.voxel_mm > 0. ? o.voxel_mm : 1.5, o.grid_min_neighbours);
    KeepWhere(cloud, keep);
    if (with_sigma) KeepWhere(sig, keep);
  } else if (o.outlier == OutlierTest::kSor && o.sor_neighbours > 0 &&
             cloud.size() > static_cast<std::size_t>(o.sor_neighbours)) {
    Cloud kept;
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(internal::ToPcl(cloud));
    sor.setMeanK(o.sor_neighbours);
    sor.setStddevMulThresh(o.sor_stddev);
    sor.filter(kept);
    cloud = internal::FromPcl(kept);
    sig.clear();
  }
  r.after_sor = cloud.size();
  if (o.smooth_radius_mm > 0. && !cloud.empty()) {
    Cloud smooth;
    pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointXYZ> mls;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    mls.setInputCloud(internal::ToPcl(cloud));
    mls.setSearchMethod(tree);
    mls.setPolynomialOrder(2);
    mls.setSearchRadius(o.smooth_radius_mm);
    mls.process(smooth);
    cloud = internal::FromPcl(smooth);
    sig.clear();
  }
  r.after_smoothing = cloud.size();
  r.points = std::move(cloud);
  if (with_sigma && sig.size() == r.points.size()) r.sigma = std::move(sig);
  return r;
}

}  // namespace tubescope
