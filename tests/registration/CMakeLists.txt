# Synthetic scenes with known truth for the registration tests and bench.
add_library(tubescope_registration_scenes STATIC registration_scenes.cc)
target_include_directories(tubescope_registration_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tubescope_registration_scenes PUBLIC tubescope::registration tubescope_testing)
tubescope_warnings(tubescope_registration_scenes)

tubescope_test(tubescope_registration_tests
  SOURCES registration_test.cc multiview_test.cc features_test.cc
  DEPS tubescope::registration tubescope::surface tubescope::cloud tubescope_registration_scenes opencv_core
       opencv_imgcodecs)
add_dependencies(tubescope_registration_tests tubescope)
