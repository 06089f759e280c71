add_executable(store_writer store_writer_main.cc)
target_link_libraries(store_writer PRIVATE tubescope::core)
tubescope_warnings(store_writer)

tubescope_test(tubescope_core_tests
  SOURCES rig_test.cc test_record_test.cc store_test.cc store_kill_test.cc
  DEPS SQLite::SQLite3)
target_compile_definitions(tubescope_core_tests PRIVATE
  TUBESCOPE_STORE_WRITER="$<TARGET_FILE:store_writer>")
add_dependencies(tubescope_core_tests store_writer)
