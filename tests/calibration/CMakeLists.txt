tubescope_test(tubescope_calibration_tests
  SOURCES record_calibration_test.cc opencv_sample_test.cc bad_input_test.cc dual_board_test.cc
    calibration_covariance_test.cc corner_phase_test.cc circle_centres_test.cc
    rectification_test.cc
  DEPS tubescope::calibration tubescope::sim tubescope::registration opencv_calib3d
    opencv_imgcodecs opencv_imgproc)
