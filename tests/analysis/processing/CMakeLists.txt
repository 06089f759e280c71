tubescope_test(tubescope_processing_tests
  SOURCES options_test.cc live_processing_test.cc stagger_rig_test.cc
  DEPS tubescope::processing tubescope::fit tubescope::sim tubescope_sim_cache)
