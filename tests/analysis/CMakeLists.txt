tubescope_test(tubescope_analysis_tests
  SOURCES reconstruction_test.cc mug_test.cc
  DEPS tubescope::analysis tubescope::acquisition opencv_calib3d)
