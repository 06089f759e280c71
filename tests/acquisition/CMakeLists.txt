add_subdirectory(sim)

# Live acquisition over GigE Vision with Aravis fake cameras on 127.0.0.1-4 (adds addresses
# to lo: needs root, as CI has). One at a time (the cameras' GVCP port is per address) and
# alone: on 2 cores a parallel CPU-heavy test starves the in-process fake cameras until GVCP
# times out and the client loses control.
add_library(tubescope_live_test_support STATIC live_test_support.cc)
target_link_libraries(tubescope_live_test_support PUBLIC tubescope_sim_cache tubescope::acquisition
                                                         opencv_imgcodecs)
tubescope_warnings(tubescope_live_test_support)
tubescope_test(tubescope_live_acquisition_tests
  SOURCES live_acquisition_test.cc live_rehearsal_test.cc host_interfaces_test.cc
  DEPS tubescope::acquisition tubescope::results tubescope::fields tubescope_live_test_support opencv_imgcodecs
  RESOURCE_LOCK gige_loopback RUN_SERIAL TIMEOUT 300)
add_dependencies(tubescope_live_acquisition_tests tubescope)
