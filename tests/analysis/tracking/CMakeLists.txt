tubescope_test(tubescope_tracking_tests
  SOURCES subset_tracker_test.cc
  DEPS tubescope::tracking)
