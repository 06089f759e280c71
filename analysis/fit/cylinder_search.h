// Finding a cylinder in a cluttered scene: the dominant plane is removed, normals are
// estimated, a RANSAC cylinder with normals (PCL) gives the inliers and a start, and the
// Ceres fit (cylinder_fit.h) refines it on those inliers. Same steps as PCL's cylinder
// segmentation tutorial, with our fit at the end.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "analysis/fit/cylinder_fit.h"

namespace tubescope {

struct CylinderSearchOptions {
  double plane_threshold = 30.;  // RANSAC plane inlier distance (units of the cloud)
  int normal_neighbours = 50;
  double normal_weight = 0.1;
  double cylinder_threshold = 50.;  // RANSAC cylinder inlier distance
  double max_radius = 100.;
  int ransac_iterations = 10000;
  CylinderFitOptions fit;  // final refinement on the RANSAC inliers

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("plane_threshold", s.plane_threshold);
    v("normal_neighbours", s.normal_neighbours);
    v("normal_weight", s.normal_weight);
    v("cylinder_threshold", s.cylinder_threshold);
    v("max_radius", s.max_radius);
    v("ransac_iterations", s.ransac_iterations);
    v("fit", s.fit);
  }
  void Check() const;
};

struct CylinderSearch {
  bool ok = false;
  std::string message;  // why not, when !ok
  std::size_t plane_inliers = 0, cylinder_inliers = 0;
  double ransac_radius = 0.;  // PCL's estimate, before our refinement
  CylinderFit fit;
};

// !ok with the reason when the cloud is too small, RANSAC finds no cylinder or the fit on its
// inliers does not converge.
CylinderSearch FindCylinder(const std::vector<Eigen::Vector3f>& points,
                            const CylinderSearchOptions& options = {});

}  // namespace tubescope
