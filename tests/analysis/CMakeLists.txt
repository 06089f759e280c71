tubescope_test(tubescope_analysis_tests
  SOURCES reconstruction_test.cc mug_test.cc stagger_test.cc cloud_filters_test.cc
    frame_pipeline_test.cc measurement_test.cc
  DEPS tubescope::analysis tubescope::acquisition opencv_calib3d)

tubescope_test(tubescope_registration_tests
  SOURCES registration_test.cc
  DEPS tubescope::analysis opencv_core)
add_dependencies(tubescope_registration_tests tubescope)
