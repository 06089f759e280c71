# A helper that holds a database's write lock (faults_cli_test.cc).
add_executable(db_locker db_locker_main.cc)
target_link_libraries(db_locker PRIVATE SQLite::SQLite3)
tubescope_warnings(db_locker)

tubescope_test(tubescope_app_tests
  SOURCES cli_test.cc calibrate_cli_test.cc process_cli_test.cc bad_input_cli_test.cc
    faults_cli_test.cc load_history_cli_test.cc cycles_cli_test.cc
    stagger_learned_cli_test.cc stagger_like_cli_test.cc fields_cli_test.cc
  DEPS tubescope::sim tubescope::calibration tubescope::processing tubescope::fields tubescope::surface tubescope_sim_cache
       opencv_imgcodecs opencv_imgproc)
target_compile_definitions(tubescope_app_tests PRIVATE
  TUBESCOPE_DB_LOCKER="$<TARGET_FILE:db_locker>")
add_dependencies(tubescope_app_tests tubescope db_locker)

# The operator console, a real Qt window under Xvfb; the live test serves
# cameras on loopback like tests/acquisition and takes the same lock.
tubescope_test(tubescope_console_tests
  SOURCES console_test.cc
  DEPS tubescope::console tubescope_sim_cache tubescope_live_test_support Qt5::Test
  RESOURCE_LOCK gige_loopback RUN_SERIAL TIMEOUT 300)
add_dependencies(tubescope_console_tests tubescope)

# Slurm for real: a single-node cluster started by the test, a job array of 3
# tasks; skipped with the reason where slurm-wlm / munge are not installed.
tubescope_test(tubescope_cluster_tests
  SOURCES cluster_cli_test.cc
  DEPS tubescope_sim_cache tubescope_local_slurm
  RESOURCE_LOCK slurm TIMEOUT 900)
add_dependencies(tubescope_cluster_tests tubescope)
