// The unwrapped radial map: a mesh's per-vertex radial deviation binned by angle
// around the Y axis (0-360°, from X towards Z) and height (Y), empty bins NaN, a row left empty
// between two filled ones filled with their mean. The report's map (reports/radial_map_render.h)
// and the bulge about the local axis (analysis/monitoring/local_bulge.h) are made from it.
#pragma once

#include <utility>
#include <vector>

#include "analysis/surface/surface_mesh.h"
#include "core/util/options.h"

namespace tubescope {

struct RadialMapOptions {
  double angle_step_deg = 4.;
  double height_step_mm = 5.;
  double min_height_mm = 0.;  // map extent; the mesh's own range is clipped to it
  double max_height_mm = 1e9;
  int min_samples = 1;  // a bin needs this many vertices
  // Mesh vertices farther than this from the cylinder are not the specimen's surface (pieces
  // of the backdrop or plate that survived the filters) and are left out.
  double max_abs_deviation_mm = 25.;

  void Check() const;  // throws OptionError naming the field
};

struct RadialMap {
  int cols = 0, rows = 0;  // angles x heights
  double angle_step_deg = 4.;
  double height0_mm = 0., height_step_mm = 5.;  // row r covers height0 + r * step ...
  std::vector<float> deviation;                 // rows x cols, NaN where no vertex fell
  float at(int row, int col) const { return deviation[static_cast<std::size_t>(row) * cols + col]; }
  double Height(int row) const { return height0_mm + (row + 0.5) * height_step_mm; }
  double Angle(int col) const { return (col + 0.5) * angle_step_deg; }
};

// The heights (Y) the mesh's vertices span, clipped to [min_mm, max_mm]; empty (second <=
// first) when none falls inside.
std::pair<double, double> HeightSpan(const TriangleMesh& mesh, double min_mm, double max_mm);

// `mesh` in the specimen frame (as process writes it), with deviation_mm set.
RadialMap UnwrapMesh(const TriangleMesh& mesh, const RadialMapOptions& options = {});

}  // namespace tubescope
