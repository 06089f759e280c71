include(GoogleTest)

# Shared test support: test main (fixed seeds), temp folders, file checksums.
add_library(tubescope_testing STATIC testing/test_main.cc testing/temp_dir.cc)
target_include_directories(tubescope_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_testing PUBLIC GTest::gtest tubescope::util)
target_compile_definitions(tubescope_testing PUBLIC
  TUBESCOPE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  TUBESCOPE_BIN="$<TARGET_FILE:tubescope>")
tubescope_warnings(tubescope_testing)

# Simulated records rendered once per build and shared by the test processes.
add_library(tubescope_sim_cache STATIC testing/sim_cache.cc)
# Keyed on the simulator's own inputs: the config and the libraries that render (sim, and the
# calibration and core code it runs), never on the unrelated live-acquisition library.
target_link_libraries(tubescope_sim_cache PUBLIC tubescope_testing tubescope::sim)
target_compile_definitions(tubescope_sim_cache PRIVATE
  TUBESCOPE_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache"
  TUBESCOPE_SIM_LIBS="$<TARGET_FILE:tubescope_sim>|$<TARGET_FILE:tubescope_calibration>|$<TARGET_FILE:tubescope_database>|$<TARGET_FILE:tubescope_record>|$<TARGET_FILE:tubescope_util>")
tubescope_warnings(tubescope_sim_cache)

# A single-node Slurm for the cluster tests.
add_library(tubescope_local_slurm STATIC testing/local_slurm.cc)
target_link_libraries(tubescope_local_slurm PUBLIC tubescope_testing)
tubescope_warnings(tubescope_local_slurm)

# tubescope_test(<name> SOURCES ... DEPS ... [LABELS ...] [RESOURCE_LOCK name] [RUN_SERIAL])
function(tubescope_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "TIMEOUT;RESOURCE_LOCK" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE tubescope_testing ${ARG_DEPS})
  tubescope_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(lock)
  if(ARG_RESOURCE_LOCK)
    set(lock RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  if(ARG_RUN_SERIAL)
    list(APPEND lock RUN_SERIAL TRUE)
  endif()
  if(ARG_LABELS)
    list(APPEND lock LABELS "${ARG_LABELS}")  # an empty LABELS would swallow the next key
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} ${lock})
endfunction()

add_subdirectory(core)
add_subdirectory(calibration)
add_subdirectory(acquisition)
add_subdirectory(analysis)
add_subdirectory(registration)
add_subdirectory(reports)
add_subdirectory(app)
add_subdirectory(fuzz)
if(TUBESCOPE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The layering of docs/architecture.md on the sources, and the test binaries of the layers
# below acquisition linking no Aravis (tests/architecture/check_layers.sh).
set(no_aravis_tests sim calibration stereo cloud fit stagger surface uncertainty monitoring
                    pipeline results processing registration reports)
list(TRANSFORM no_aravis_tests REPLACE "(.+)" "$<TARGET_FILE:tubescope_\\1_tests>")
add_test(NAME architecture.layering
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.sh ${PROJECT_SOURCE_DIR}
                 --no-aravis ${no_aravis_tests})
# The README and docs/ stand alone in a clone (tests/architecture/check_docs.sh).
add_test(NAME architecture.docs_stand_alone
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_docs.sh ${PROJECT_SOURCE_DIR})
# No function body longer than 80 lines outside the data tables of long_functions.txt.
add_test(NAME architecture.function_lengths
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/function_lengths.py
                 --allow ${CMAKE_CURRENT_SOURCE_DIR}/architecture/long_functions.txt
                 ${PROJECT_SOURCE_DIR} core calibration acquisition analysis registration reports
                 app tests)
