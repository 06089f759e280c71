# tubescope_monitoring: what is watched over a test: the bulge about the local axis and its
# onset, the live bulge watch, rig drift alarms, metrics against the laser.
tubescope_library(monitoring
  SOURCES
    bulge_watch.cc
    local_bulge.cc
    metrics.cc
    rig_drift.cc
  PUBLIC_DEPS
    tubescope::surface tubescope::record
  PRIVATE_DEPS
    tubescope::fit)
