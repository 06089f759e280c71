tubescope_library(analysis
  SOURCES
    cloud_filters.cc
    cloud_io.cc
    cylinder_fit.cc
    cylinder_search.cc
    stagger_correction.cc
    stereo_reconstruction.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core
  PRIVATE_DEPS
    opencv_calib3d opencv_imgproc Ceres::ceres tubescope_pcl)
