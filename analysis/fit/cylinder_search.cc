#include "analysis/fit/cylinder_search.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cstdlib>

namespace tubescope {

void CylinderSearchOptions::Check() const {
  options::ExpectPositive("plane_threshold", plane_threshold);
  options::ExpectInRange("normal_neighbours", normal_neighbours, 3, 1000);
  options::ExpectInRange("normal_weight", normal_weight, 0., 1.);
  options::ExpectPositive("cylinder_threshold", cylinder_threshold);
  options::ExpectPositive("max_radius", max_radius);
  options::ExpectInRange("ransac_iterations", ransac_iterations, 1, 100000000);
  options::CheckWithin("fit", fit);
}

CylinderSearch FindCylinder(const std::vector<Eigen::Vector3f>& points,
                            const CylinderSearchOptions& o) {
  CylinderSearch out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  if (cloud->size() < 100) {
    out.message = "too few points (" + std::to_string(cloud->size()) + ", at least 100)";
    return out;
  }

  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setSearchMethod(tree);
  ne.setInputCloud(cloud);
  ne.setKSearch(o.normal_neighbours);
  ne.compute(*normals);

  // Dominant plane out.
  std::srand(0);  // PCL's RANSAC draws from rand(): fixed, so results repeat
  pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
  pcl::PointIndices::Ptr plane(new pcl::PointIndices);
  pcl::ModelCoefficients coeffs;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_NORMAL_PLANE);
  seg.setNormalDistanceWeight(o.normal_weight);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setMaxIterations(100);
  seg.setDistanceThreshold(o.plane_threshold);
  seg.setInputCloud(cloud);
  seg.setInputNormals(normals);
  seg.segment(*plane, coeffs);
  out.plane_inliers = plane->indices.size();

  pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr rest_normals(new pcl::PointCloud<pcl::Normal>);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(cloud);
  extract.setIndices(plane);
  extract.setNegative(true);
  extract.filter(*rest);
  pcl::ExtractIndices<pcl::Normal> extract_n;
  extract_n.setInputCloud(normals);
  extract_n.setIndices(plane);
  extract_n.setNegative(true);
  extract_n.filter(*rest_normals);

  pcl::PointIndices::Ptr cyl(new pcl::PointIndices);
  seg.setModelType(pcl::SACMODEL_CYLINDER);
  seg.setMaxIterations(o.ransac_iterations);
  seg.setDistanceThreshold(o.cylinder_threshold);
  seg.setRadiusLimits(0., o.max_radius);
  seg.setInputCloud(rest);
  seg.setInputNormals(rest_normals);
  seg.segment(*cyl, coeffs);
  out.cylinder_inliers = cyl->indices.size();
  if (cyl->indices.size() < 10 || coeffs.values.size() < 7) {
    out.message = "RANSAC found no cylinder (" + std::to_string(cyl->indices.size()) + " inliers)";
    return out;
  }
  out.ransac_radius = coeffs.values[6];

  std::vector<Eigen::Vector3f> inliers;
  for (int i : cyl->indices) inliers.push_back((*rest)[i].getVector3fMap());
  const auto& k = coeffs.values;
  CylinderPrior prior;
  prior.start =
      CylinderStart{Eigen::Vector3d(k[3], k[4], k[5]), Eigen::Vector3d(k[0], k[1], k[2]), k[6]};
  out.fit = FitCylinder(inliers, o.fit, {}, prior);
  out.ok = out.fit.ok;
  if (!out.ok) out.message = "the fit on the RANSAC inliers did not converge: " + out.fit.message;
  return out;
}

}  // namespace tubescope
