# The parsers' fuzz targets (fuzz_targets.h), replayed on every seed and regression by
# tubescope_input_tests, and, with TUBESCOPE_FUZZ (clang), one libFuzzer binary per target
# (scripts/fuzz builds and runs them).
add_library(tubescope_fuzz_targets STATIC fuzz_targets.cc)
target_include_directories(tubescope_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_fuzz_targets PUBLIC tubescope::cloud tubescope::surface tubescope::registration
                                                    tubescope::calibration tubescope::database tubescope::record tubescope::util
                                                    opencv_imgcodecs)
tubescope_warnings(tubescope_fuzz_targets)

tubescope_test(tubescope_input_tests
  SOURCES input_test.cc
  DEPS tubescope_fuzz_targets)

if(TUBESCOPE_FUZZ)
  foreach(target rig calibration index_csv laser_csv pcf ply_mesh ply_cloud pcd image database
                 controller_log)
    add_executable(fuzz_${target} fuzz_main.cc)
    target_compile_definitions(fuzz_${target} PRIVATE TUBESCOPE_FUZZ_TARGET="${target}")
    target_link_libraries(fuzz_${target} PRIVATE tubescope_fuzz_targets)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
