# A writer process for the kill test: commits frames slowly enough to be SIGKILLed mid-run.
add_executable(result_store_writer result_store_writer_main.cc)
target_link_libraries(result_store_writer PRIVATE tubescope::results)
tubescope_warnings(result_store_writer)

tubescope_test(tubescope_results_tests
  SOURCES result_store_test.cc shard_store_test.cc result_store_kill_test.cc
  DEPS tubescope::results)
target_compile_definitions(tubescope_results_tests PRIVATE
  TUBESCOPE_RESULT_STORE_WRITER="$<TARGET_FILE:result_store_writer>")
add_dependencies(tubescope_results_tests result_store_writer)
