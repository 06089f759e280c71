# tubescope_acquisition: filled by its own issue (see docs/architecture.md); an interface target
# until it has sources, so that higher layers can already link it.
add_library(tubescope_acquisition INTERFACE)
add_library(tubescope::acquisition ALIAS tubescope_acquisition)
target_link_libraries(tubescope_acquisition INTERFACE tubescope::core)
