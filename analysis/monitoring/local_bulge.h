// The bulge (local buckling) amplitude of a frame measured around the column's local,
// swayed axis, so that sway and tilt do not count as bulge, and the onset of local buckling in
// a series of frames (docs/load-history.md "Bulge and its onset").
//
// A frame's mesh (in its own specimen frame, as process writes it) is cut into rows of
// `height_step_mm`; a robust circle per row gives the section's centre; the local axis is a
// robust polynomial x(h), z(h) through those centres (a cantilever's deflection is cubic in h,
// tilt linear), which the few rows a bulge pushes sideways do not follow. Each vertex's radius
// about the local axis minus the undeformed radius of its row (the first frame's profile) is
// its radial deviation; the amplitude is the largest mean over a window of bins.
// Deviations are from the first frame's shape bin by bin (RadiusProfile), the "undeformed
// radius" of each section at each angle.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "analysis/surface/surface_mesh.h"

namespace tubescope {

struct LocalBulgeOptions {
  double angle_step_deg = 4.;
  double height_step_mm = 5.;
  double min_height_mm = 20.;  // the mesh's trimmed lower border stays out
  double max_height_mm = 1e9;
  int axis_degree = 3;                   // of the local axis' polynomial in h
  int min_row_points = 30;               // vertices for a row's circle
  double max_abs_deviation_mm = 25.;     // farther from the local circle: not the specimen
  int window_rows = 3, window_cols = 3;  // the amplitude's window (15 mm x 12°); odd
  double noise_k = 5.;                   // the noise band's width in robust sigmas (BulgeBand)

  void Check() const;  // throws OptionError naming the field
};

// The undeformed shape: the mean radius about the local axis per bin of the radial map, and
// the median per row (NaN where empty). Deviations from it, not from one radius for the whole
// section, so what the specimen had before loading (a weld seam, out-of-roundness) and what
// the stereo rig sees the same way every frame are not taken for a bulge.
struct RadiusProfile {
  double height0_mm = 0., height_step_mm = 5., angle_step_deg = 4.;
  int cols = 0;
  std::vector<double> radius_mm;      // per row
  std::vector<double> bin_radius_mm;  // rows x cols
  // The bin's, else the row's, else the mean of the filled rows.
  double At(double height_mm, double angle_deg) const;
  bool empty() const { return radius_mm.empty(); }
};

struct LocalBulge {
  bool ok = false;
  std::string message;  // why not
  // The largest window mean of the outward deviation, and the peak under it: the window's
  // averaging taken back out by the parabola through its neighbours in height and angle.
  double window_mm = 0.;
  double amplitude_mm = 0.;
  double height_mm = 0., angle_deg = 0.;  // of that window's centre (angle from X towards Z)
  double median_mm = 0.;                  // median window mean: the deviation field's level
  double noise_mm = 0.;                   // 1.4826 x MAD of the window means: its spread
  int rows_used = 0;                      // rows whose circle made the local axis
  RadiusProfile profile;                  // this frame's own shape (a reference for later frames)
  // Measured against its own shape (no reference given): the undeformed state by definition,
  // its deviations all zero.
  bool is_reference = false;
};

// `reference`: the undeformed profile (the first frame's LocalBulge::profile); none (or empty)
// = this frame is the reference (its deviations are then from its own profile).
LocalBulge MeasureLocalBulge(const TriangleMesh& mesh,
                             const std::optional<RadiusProfile>& reference,
                             const LocalBulgeOptions& options = {});

// The noise band and the onset of local buckling in a series of frames (in frame order).
// The amplitude is a maximum over the whole map, so an undeformed column shows one too, and
// its scatter from frame to frame is what the band must hold: the baseline is the median and
// robust spread (1.4826 MAD) of the amplitudes of the first `baseline_frames` measured frames
// after the reference (e.g. the first cycle's), and a frame is beyond the band when
//   amplitude > baseline + k * max(baseline spread, the frame's own spread noise_mm)
// (the frame's spread grows with deformation that is not local, such as ovalization, and
// keeps it from being called a buckle). The onset is the first frame after the baseline beyond
// the band whose next measured frame is beyond it too (the last frame cannot be confirmed).
struct BulgeBand {
  double baseline_mm = 0., spread_mm = 0.;
  int baseline_frames = 0;  // used; 0 = too few frames for a band
  double k = 5.;
  double Upper(const LocalBulge& b) const {
    return baseline_mm + k * std::max(spread_mm, b.noise_mm);
  }
  bool Beyond(const LocalBulge& b) const {
    return baseline_frames > 0 && b.ok && !b.is_reference && b.amplitude_mm > Upper(b);
  }
};
struct BulgeOnset {
  std::size_t index = 0;  // into the series
  int frame = 0;
};
// At least 2 baseline frames are needed (fewer: no band, no onset).
BulgeBand FindBulgeBand(const std::vector<LocalBulge>& bulges, int baseline_frames, double k);
std::optional<BulgeOnset> FindBulgeOnset(const std::vector<int>& frames,
                                         const std::vector<LocalBulge>& bulges,
                                         const BulgeBand& band);

}  // namespace tubescope
