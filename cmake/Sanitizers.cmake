# TUBESCOPE_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on all of our code (any
# error aborts). TUBESCOPE_FUZZ adds clang's coverage instrumentation for libFuzzer
# (tests/fuzz, scripts/fuzz). The system libraries (OpenCV, PCL, SQLite) are not instrumented.
if(TUBESCOPE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TUBESCOPE_FUZZ needs clang (CXX=clang++; scripts/fuzz does this)")
  endif()
  set(TUBESCOPE_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(TUBESCOPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
  message(STATUS "sanitizers: address, undefined")
endif()
