# tubescope_util: errors, logging, progress, the options machinery, atomic files, checksums,
# CSV, subprocesses, temporary files, the YAML syntax check, the software version.
configure_file(version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)

tubescope_library(util
  SOURCES
    atomic_file.cc
    checksum.cc
    csv.cc
    error.cc
    log.cc
    memory.cc
    options.cc
    simd.cc
    subprocess.cc
    temp_file.cc
    yaml_check.cc
    ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  PUBLIC_DEPS
    fmt::fmt
  PRIVATE_DEPS
    PkgConfig::YAML spdlog::spdlog Threads::Threads)
