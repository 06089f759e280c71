tubescope_test(tubescope_pipeline_tests
  SOURCES frame_pipeline_test.cc section_axis_test.cc
  DEPS tubescope::pipeline tubescope::sim)
