tubescope_test(tubescope_app_tests
  SOURCES cli_test.cc calibrate_cli_test.cc process_cli_test.cc
  DEPS tubescope::sim tubescope::calibration tubescope::analysis tubescope_sim_cache
       opencv_imgcodecs)
add_dependencies(tubescope_app_tests tubescope)
