# tubescope_surface: the specimen frame, the height-field and Poisson meshes with their radial
# deviation, the sections' diameters and the unwrapped radial map.
tubescope_library(surface
  SOURCES
    height_field_mesh.cc
    radial_map.cc
    sections.cc
    specimen_frame.cc
    surface_mesh.cc
  PUBLIC_DEPS
    tubescope::fit tubescope::record
  PRIVATE_DEPS
    tubescope::cloud tubescope_pcl)
