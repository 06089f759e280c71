tubescope_test(tubescope_monitoring_tests
  SOURCES metrics_test.cc rig_drift_test.cc local_bulge_test.cc
  DEPS tubescope::monitoring)
