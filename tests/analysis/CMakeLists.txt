# A writer process for the kill test: commits frames slowly enough to be SIGKILLed mid-run.
add_executable(result_store_writer result_store_writer_main.cc)
target_link_libraries(result_store_writer PRIVATE tubescope::analysis)
tubescope_warnings(result_store_writer)

tubescope_test(tubescope_analysis_tests
  SOURCES reconstruction_test.cc mug_test.cc stagger_test.cc cloud_filters_test.cc
    frame_pipeline_test.cc measurement_test.cc result_store_test.cc shard_store_test.cc result_store_kill_test.cc
    options_test.cc height_field_mesh_test.cc live_processing_test.cc rig_drift_test.cc
    dic_refine_test.cc dic_epipolar_test.cc uncertainty_test.cc local_bulge_test.cc learned_stagger_test.cc
  DEPS tubescope::analysis tubescope::sim tubescope_sim_cache opencv_calib3d)
target_compile_definitions(tubescope_analysis_tests PRIVATE
  TUBESCOPE_RESULT_STORE_WRITER="$<TARGET_FILE:result_store_writer>")
add_dependencies(tubescope_analysis_tests result_store_writer)

add_subdirectory(registration)
