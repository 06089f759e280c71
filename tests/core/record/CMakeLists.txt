tubescope_test(tubescope_record_tests
  SOURCES rig_test.cc test_record_test.cc load_history_test.cc
  DEPS tubescope::record tubescope::database)
