# The tube pipeline, one target a stage (docs/architecture.md): stereo matching, clouds, fits,
# the stagger correction, the surface and its sections, uncertainty, monitoring, the frame
# pipeline, the stored results and the processing of records.
add_subdirectory(stereo)
add_subdirectory(tracking)
add_subdirectory(cloud)
add_subdirectory(fit)
add_subdirectory(stagger)
add_subdirectory(surface)
add_subdirectory(fields)
add_subdirectory(uncertainty)
add_subdirectory(monitoring)
add_subdirectory(pipeline)
add_subdirectory(results)
add_subdirectory(processing)
