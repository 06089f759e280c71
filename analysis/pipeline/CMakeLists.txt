# tubescope_pipeline: one frame end to end (stereo, filters, stagger, fits, mesh, sections)
# and its uncertainty.
tubescope_library(pipeline
  SOURCES
    frame_pipeline.cc
    frame_result.cc
    frame_uncertainty.cc
    internal/crossing_window.cc
    measure_clouds.cc
    pipeline_options.cc
  PUBLIC_DEPS
    tubescope::stereo tubescope::cloud tubescope::fit tubescope::stagger tubescope::surface
    tubescope::uncertainty tubescope::calibration tubescope::record)
