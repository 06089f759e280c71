# tubescope_fit: circle and cylinder fits (Ceres), the cylinder search in a cluttered scene
# (PCL), robust rows and sigma weights.
tubescope_library(fit
  SOURCES
    circle_fit.cc
    cylinder_fit.cc
    cylinder_search.cc
  PUBLIC_DEPS
    tubescope::util Eigen3::Eigen
  PRIVATE_DEPS
    Ceres::ceres tubescope_pcl)
