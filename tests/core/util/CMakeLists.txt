tubescope_test(tubescope_util_tests
  SOURCES options_test.cc atomic_file_test.cc
  DEPS tubescope::util tubescope::record)
