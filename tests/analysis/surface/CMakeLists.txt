tubescope_test(tubescope_surface_tests
  SOURCES surface_test.cc height_field_mesh_test.cc
  DEPS tubescope::surface tubescope::pipeline tubescope::sim)
