# tubescope_cloud: point clouds: the filters, the voxel index, PCD/PLY files and their checks.
# pcl_cloud.h (PCL conversions and the voxel grid) is for .cc files only, here and in surface/.
tubescope_library(cloud
  SOURCES
    cloud_filters.cc
    cloud_io.cc
    internal/cloud_file_check.cc
    voxel_index.cc
  PUBLIC_DEPS
    tubescope::util Eigen3::Eigen opencv_core
  PRIVATE_DEPS
    tubescope_pcl)
