tubescope_test(tubescope_pipeline_tests
  SOURCES crossing_window_test.cc frame_pipeline_test.cc section_axis_test.cc
  DEPS tubescope::pipeline tubescope::sim)
