# tubescope_reports: filled by its own issue (see docs/architecture.md); an interface target
# until it has sources, so that higher layers can already link it.
add_library(tubescope_reports INTERFACE)
add_library(tubescope::reports ALIAS tubescope_reports)
target_link_libraries(tubescope_reports INTERFACE tubescope::core)
