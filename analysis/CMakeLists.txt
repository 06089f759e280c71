tubescope_library(analysis
  SOURCES
    cylinder_fit.cc
    stereo_reconstruction.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::core
  PRIVATE_DEPS
    opencv_calib3d opencv_imgproc Ceres::ceres)
