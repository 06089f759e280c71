tubescope_test(tubescope_fields_tests
  SOURCES frame_field_test.cc field_options_test.cc noise_floor_test.cc
    virtual_gauge_test.cc
  DEPS tubescope::fields)
