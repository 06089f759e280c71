tubescope_test(tubescope_acquisition_tests
  SOURCES sim_camera_test.cc scene_test.cc sim_calibration_test.cc simulate_record_test.cc
  DEPS tubescope::acquisition opencv_calib3d opencv_imgcodecs)
