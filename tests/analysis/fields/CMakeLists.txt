tubescope_test(tubescope_fields_tests
  SOURCES frame_field_test.cc field_options_test.cc noise_floor_test.cc
    pair_bias_test.cc stagger_hold_test.cc virtual_extensometer_test.cc virtual_gauge_test.cc
  DEPS tubescope::fields)
