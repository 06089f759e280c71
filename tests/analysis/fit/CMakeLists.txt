tubescope_test(tubescope_fit_tests
  SOURCES fit_test.cc mug_test.cc
  DEPS tubescope::fit tubescope::cloud)
