# Use ccache when it is installed (rebuilds on 2 cores are otherwise slow).
find_program(TUBESCOPE_CCACHE ccache)
if(TUBESCOPE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${TUBESCOPE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TUBESCOPE_CCACHE})
  message(STATUS "ccache: ${TUBESCOPE_CCACHE}")
endif()
