# tubescope_record: the record model: rig.yaml (Rig), board geometry, poses, the test record
# (paths, enumeration, CSV inputs, the results/ guard), the loading history and controller
# logs, and the measurement types a processed frame stores.
tubescope_library(record
  SOURCES
    board_layout.cc
    controller_log.cc
    gauge_log.cc
    log_table.cc
    load_history.cc
    measurement.cc
    pose.cc
    rig.cc
    test_record.cc
  PUBLIC_DEPS
    tubescope::util Eigen3::Eigen
  PRIVATE_DEPS
    opencv_core)
