tubescope_test(tubescope_cloud_tests
  SOURCES cloud_filters_test.cc
  DEPS tubescope::cloud)
