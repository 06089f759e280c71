tubescope_test(tubescope_tracking_tests
  SOURCES subset_tracker_test.cc tracking_render_test.cc surface_strain_test.cc
  DEPS tubescope::tracking tubescope::sim tubescope::record tubescope_sim_cache tubescope::calibration opencv_imgcodecs)
