// The measurement resolution of the fields from stationary frames (docs/tracking.md, "The noise
// floor"): over frames where nothing moved, the spread of each displacement component and each
// strain component about its frame's mean, pooled over points and frames, for all points, each
// pair and the pairs' overlap; the strain at the run's own window (as stored) and recomputed
// from the same points at fixed windows (resolution against spatial resolution).
#pragma once

#include <string>
#include <vector>

#include "analysis/fields/frame_field.h"
#include "analysis/tracking/surface_strain.h"

namespace tubescope {

struct NoiseFloorRow {
  std::string scope;        // "all", a pair's id, or "overlap"
  double window_mm = 0.;    // 0: the stored strain (the run's own windows)
  int frames = 0;           // frames with at least two values
  long samples = 0;         // point values pooled (displacement)
  long strain_samples = 0;  // point values pooled (strain)
  // Standard deviations about each frame's mean (mm; strain mm/mm); NaN where too few values.
  double u_radial_mm = 0., u_tangential_mm = 0., u_axial_mm = 0.;
  double e_hoop = 0., e_axial = 0., e_shear = 0.;
};

struct NoiseFloor {
  std::vector<int> frames;          // the frames measured
  double stored_window_mm = 0.;     // the stored strain's median window (mm)
  std::vector<NoiseFloorRow> rows;  // per scope: the stored strain, then each window
};

// The noise floor of `fields` (stationary frames of one reference; the reference frame itself
// is left out, its displacement being zero by construction). `pair_ids`: the rig's pair ids by
// index. `windows_mm`: the fixed strain windows to recompute (a quadratic fit with the
// third-order part from 2.5 windows, no growth). Throws Error when no frame other than the
// reference is given.
NoiseFloor MeasureNoiseFloor(const std::vector<FrameField>& fields,
                             const std::vector<std::string>& pair_ids,
                             const std::vector<double>& windows_mm);

// `field` with its hoop, axial and shear strains recomputed from its points' places with
// `options` (each pair a group; no point sigmas, so no strain sigmas): NaN where no strain.
FrameField StrainsAt(FrameField field, const StrainOptions& options);

// The noise floor as JSON: `frames`, `window_mm` (the stored strain's median window),
// `displacement_std_mm` {radial, tangential, axial} and `strain_std` {e_hoop, e_axial, e_shear}
// of all points at the stored strain, and `rows` (every scope and window; NaN as null).
std::string NoiseFloorJson(const NoiseFloor& n);

}  // namespace tubescope
