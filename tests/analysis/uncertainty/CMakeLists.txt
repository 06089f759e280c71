tubescope_test(tubescope_uncertainty_tests
  SOURCES uncertainty_test.cc
  DEPS tubescope::uncertainty opencv_calib3d)
