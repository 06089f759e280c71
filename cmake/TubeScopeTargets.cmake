# Helpers that give every target the same warnings and naming.

function(tubescope_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wno-unused-parameter
                                           -Wno-missing-field-initializers
                                           # GCC 12 false positives on std::string (bug 105329)
                                           $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  if(TUBESCOPE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# tubescope_library(<folder> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Creates tubescope_<folder> with alias tubescope::<folder>; the repository root is the
# include root, so headers are included as "core/record/rig.h".
function(tubescope_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target tubescope_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(tubescope::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  tubescope_warnings(${target})
endfunction()
