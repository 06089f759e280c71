# Software version recorded with every run: project version plus the git commit.
find_package(Git QUIET)
set(TUBESCOPE_GIT_DESCRIBE "unknown")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(
    COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=10
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    OUTPUT_VARIABLE TUBESCOPE_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT TUBESCOPE_GIT_DESCRIBE)
    set(TUBESCOPE_GIT_DESCRIBE "unknown")
  endif()
endif()
