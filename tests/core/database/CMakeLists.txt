tubescope_test(tubescope_database_tests
  SOURCES database_test.cc
  DEPS tubescope::database SQLite::SQLite3)
