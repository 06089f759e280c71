// Stage 6, the default mesher: the specimen is a tube, so its surface is a height field
// r(θ, h) around the fitted axis. The points are binned on a grid in angle x height (cells of
// about `cell_mm` on the surface), each cell gets a robust radius (median, then the mean of
// the points within 3 MADs of it); cells far from the tube, without a seen neighbour or
// spiking against their neighbours are dropped, the rest smoothed over their neighbours,
// holes of a few cells bounded by seen cells on both sides are interpolated, and the cells
// are joined into triangles, only where cells were seen. O(n) plus a grid pass: tens of
// milliseconds where Poisson takes a second (docs/analysis.md compares them).
#pragma once

#include <Eigen/Core>

#include <vector>

#include "analysis/surface/surface_mesh.h"
#include "core/util/options.h"

namespace tubescope {

struct HeightFieldOptions {
  double cell_mm = 3.;      // cell size along the axis and around it (at the median radius)
  int min_cell_points = 1;  // fewer points = an empty cell
  // Each seen cell's radius becomes the point-weighted mean of the seen cells within this
  // many cells around it (stereo points scatter ~1 mm; one 3 mm cell holds a handful).
  int smooth_cells = 2;
  // Along the height the smoothing fits a quadratic over 2 smooth_cells rows either side
  // instead of averaging, so that a bulge keeps its curvature (docs/decisions.md, "Meshes").
  bool keep_height_curvature = true;
  int max_gap_cells = 3;  // holes up to this many cells across are interpolated
  double spike_mm = 2.;   // a cell this far from its neighbours' median radius is dropped
  // A cell this far from the median radius of all points is not the specimen (clutter in the
  // ROI box, mismatches); large enough for local buckling.
  double max_deviation_mm = 25.;
  double min_fragment_fraction = 0.02;  // as MeshOptions (pieces smaller than this are removed)

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("cell_mm", s.cell_mm);
    v("min_cell_points", s.min_cell_points);
    v("smooth_cells", s.smooth_cells);
    v("keep_height_curvature", s.keep_height_curvature);
    v("max_gap_cells", s.max_gap_cells);
    v("spike_mm", s.spike_mm);
    v("max_deviation_mm", s.max_deviation_mm);
    v("min_fragment_fraction", s.min_fragment_fraction);
  }
  void Check() const;
};

// `axis_point`, `axis_dir`: the specimen axis. Angles are measured from the component of the
// X axis across `axis_dir` (in the specimen frame: from +X, the laser line, towards +Z), so
// the laser line runs through cell centres. Vertices are the cell centres at their radius.
MeshResult BuildHeightFieldMesh(const std::vector<Eigen::Vector3f>& points,
                                const Eigen::Vector3d& axis_point, const Eigen::Vector3d& axis_dir,
                                const HeightFieldOptions& options = {});

}  // namespace tubescope
