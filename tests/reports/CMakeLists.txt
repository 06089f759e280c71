tubescope_test(tubescope_reports_tests
  SOURCES radial_map_test.cc deformation_render_test.cc chart_test.cc
  DEPS tubescope::reports tubescope::analysis tubescope::acquisition opencv_imgcodecs)
