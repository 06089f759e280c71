# Rendering tests need an X display: ctest runs under xvfb-run (scripts/test).
add_library(tubescope_synthetic_record STATIC synthetic_record.cc)
target_link_libraries(tubescope_synthetic_record PUBLIC tubescope_testing tubescope::results
                                                        tubescope::pipeline tubescope::database)
tubescope_warnings(tubescope_synthetic_record)

tubescope_test(tubescope_reports_tests
  SOURCES radial_map_test.cc deformation_render_test.cc chart_test.cc viewer_test.cc
          report_outputs_test.cc
  DEPS tubescope::reports tubescope::pipeline tubescope::sim tubescope_synthetic_record
       opencv_imgcodecs)
