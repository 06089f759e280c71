# tubescope_fields: the rig's material points through a test, their displacement and the
# surface's strain per frame (docs/tracking.md), and the per-frame field files.
tubescope_library(fields
  SOURCES
    field_options.cc
    field_tracker.cc
    frame_field.cc
    noise_floor.cc
    pair_bias.cc
    stagger_hold.cc
    instrument_spec.cc
    surface_fit.cc
    virtual_extensometer.cc
    virtual_gauge.cc
    virtual_instruments.cc
  PUBLIC_DEPS
    tubescope::tracking tubescope::surface tubescope::fit tubescope::calibration
    tubescope::record tubescope::util opencv_core Eigen3::Eigen
  PRIVATE_DEPS
    tubescope::uncertainty opencv_imgproc nlohmann_json::nlohmann_json)
