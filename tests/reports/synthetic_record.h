// A processed test record made without cameras or stereo, for the report, viewer, sequence and
// export tests and the 100-frame report bench: the hand-made record-minimal (rig.yaml, laser
// readings) copied into a folder, and a store with N done frames, each with a cylinder mesh
// of radius 101.5 mm carrying a Gaussian bulge that grows linearly from 0 (frame 0) to
// `final_bulge_mm` (last frame) at `bulge_height_mm` / `bulge_angle_deg` (from the specimen's
// X axis towards Z: 90° faces the cameras), diameters, stagger, cylinders and timings.
#pragma once

#include <filesystem>
#include <string>

#include "analysis/surface/surface_mesh.h"

namespace tubescope::testing {

struct SyntheticRecordOptions {
  int frames = 3;
  double final_bulge_mm = 6.;
  double bulge_height_mm = 150.;
  double bulge_angle_deg = 90.;
  int mesh_columns = 180, mesh_rows = 130;  // ~23k vertices, ~47k faces: a Poisson mesh's size
  std::string weak_flag;  // the last frame's corrected mesh diameter at 150 mm: this flag
};

// Cylinder of `radius` along Y from 0 to `length_mm` with a Gaussian bulge (standard
// deviations sigma_h_mm in height, sigma_deg around); deviation_mm = the bulge.
TriangleMesh BulgedCylinderMesh(double radius, double amplitude_mm, double height_mm,
                                double angle_deg, int columns, int rows, double length_mm = 650.,
                                double sigma_h_mm = 40., double sigma_deg = 35.);

// Creates `dir` (must not exist) as a processed record; returns dir.
std::filesystem::path MakeSyntheticRecord(const std::filesystem::path& dir,
                                          const SyntheticRecordOptions& options = {});

}  // namespace tubescope::testing
