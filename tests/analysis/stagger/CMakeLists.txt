tubescope_test(tubescope_stagger_tests
  SOURCES stagger_test.cc learned_stagger_test.cc
  DEPS tubescope::stagger tubescope::pipeline tubescope::processing tubescope::sim
       tubescope_sim_cache)
