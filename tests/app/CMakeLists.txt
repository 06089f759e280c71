tubescope_test(tubescope_app_tests
  SOURCES cli_test.cc calibrate_cli_test.cc process_cli_test.cc
  DEPS tubescope::acquisition tubescope::calibration tubescope::analysis tubescope_sim_cache)
add_dependencies(tubescope_app_tests tubescope)
