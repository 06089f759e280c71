tubescope_test(tubescope_core_tests
  SOURCES rig_test.cc test_record_test.cc database_test.cc options_test.cc load_history_test.cc
    atomic_file_test.cc
  DEPS SQLite::SQLite3)
