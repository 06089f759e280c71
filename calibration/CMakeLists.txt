# tubescope_calibration: filled by its own issue (see docs/architecture.md); an interface target
# until it has sources, so that higher layers can already link it.
add_library(tubescope_calibration INTERFACE)
add_library(tubescope::calibration ALIAS tubescope_calibration)
target_link_libraries(tubescope_calibration INTERFACE tubescope::core)
