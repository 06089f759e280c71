include(GoogleTest)

# Shared test support: test main (fixed seeds), temp folders, file checksums.
add_library(tubescope_testing STATIC testing/test_main.cc testing/temp_dir.cc)
target_include_directories(tubescope_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_testing PUBLIC GTest::gtest tubescope::core)
target_compile_definitions(tubescope_testing PUBLIC
  TUBESCOPE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  TUBESCOPE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  TUBESCOPE_BIN="$<TARGET_FILE:tubescope>")
tubescope_warnings(tubescope_testing)

# tubescope_test(<name> SOURCES ... DEPS ... [LABELS ...])
function(tubescope_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE tubescope_testing ${ARG_DEPS})
  tubescope_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(core)
add_subdirectory(calibration)
add_subdirectory(acquisition)
add_subdirectory(analysis)
add_subdirectory(reports)
add_subdirectory(app)
if(TUBESCOPE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
