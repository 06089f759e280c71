configure_file(version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)

tubescope_library(core
  SOURCES
    atomic_file.cc
    board_layout.cc
    checksum.cc
    controller_log.cc
    csv.cc
    database.cc
    database_schema.cc
    error.cc
    event_store.cc
    load_history.cc
    load_history_store.cc
    log.cc
    memory.cc
    options.cc
    pose.cc
    record_summary.cc
    rig.cc
    run_store.cc
    slurm.cc
    subprocess.cc
    temp_file.cc
    test_record.cc
    yaml_check.cc
    ${CMAKE_CURRENT_BINARY_DIR}/version.cc
  PUBLIC_DEPS
    Eigen3::Eigen fmt::fmt
  PRIVATE_DEPS
    opencv_core PkgConfig::YAML SQLite::SQLite3 spdlog::spdlog Threads::Threads)
