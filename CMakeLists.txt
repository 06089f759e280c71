cmake_minimum_required(VERSION 3.25)
# C is enabled as well: Debian's VTK (pulled in by PCL) is built with MPI and
# FindMPI needs the C language (see docs/building.md).
project(TubeScope VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set_property(GLOBAL PROPERTY GLOBAL_DEPENDS_NO_CYCLES ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TUBESCOPE_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(TUBESCOPE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TUBESCOPE_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(TUBESCOPE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer"
       OFF)
option(TUBESCOPE_FUZZ "Also build the libFuzzer harnesses (clang; implies TUBESCOPE_SANITIZE)"
       OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Ccache)
include(Sanitizers)
include(Dependencies)
include(TubeScopeTargets)
include(Version)

add_subdirectory(core)
add_subdirectory(calibration)
add_subdirectory(acquisition)
add_subdirectory(analysis)
add_subdirectory(registration)
add_subdirectory(reports)
add_subdirectory(app)

if(TUBESCOPE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
