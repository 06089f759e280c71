tubescope_library(calibration
  SOURCES
    board_detection.cc
    calibration.cc
    calibration_covariance.cc
    circle_centres.cc
    calibration_store.cc
    image_io.cc
    calibration_report.cc
    geometric_calibration.cc
    record_calibration.cc
    rectification.cc
  PUBLIC_DEPS
    tubescope::database tubescope::record tubescope::util opencv_core
  PRIVATE_DEPS
    opencv_calib3d opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json Ceres::ceres)
