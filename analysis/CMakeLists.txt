# tubescope_analysis: filled by its own issue (see docs/architecture.md); an interface target
# until it has sources, so that higher layers can already link it.
add_library(tubescope_analysis INTERFACE)
add_library(tubescope::analysis ALIAS tubescope_analysis)
target_link_libraries(tubescope_analysis INTERFACE tubescope::core)
