// Options of the displacement and strain fields (docs/tracking.md): which frame is the
// reference, the grid of material points on each pair's left camera, the tracking and the
// strain window.
#pragma once

#include <optional>

#include "analysis/tracking/subset_tracker.h"
#include "analysis/tracking/surface_strain.h"
#include "core/util/options.h"

namespace tubescope {

struct FieldOptions {
  bool enabled = true;                 // `process` computes the fields (--no-fields: off)
  std::optional<int> reference_frame;  // none: the first done frame (--reference N)
  int grid_step_px = 14;               // material points every this many px of the left image
  // ... or closer, so that they are at most this far apart on the tube (mm; the strain
  // window needs its neighbours; 0: the step alone).
  double max_spacing_mm = 8.5;
  int search_px = 20;  // how far a point is searched for from its last place
  // A point is followed only where the fitted cylinder's normal is within this angle of both
  // cameras' rays (grazing views match poorly).
  double max_incidence_deg = 45.;
  // When more than this share of the points a pair followed in the previous frame is lost in
  // this one, the pair's reference moves to the previous frame (kept when that follows more
  // points); 1: never.
  double update_lost_fraction = 0.05;
  // A frame is at zero load when its |load| (|displacement| where the log has no load) is at
  // most this share of the loading history's largest; there a pair whose reference moved
  // returns to the first reference when that follows as many points. 0: never.
  double reanchor_load_fraction = 0.02;
  // A first-order subset reads a curved displacement smoothed over its footprint (a bulge's
  // peak under-read, its flanks over-read); that smoothing is undone with the displacement's
  // curvature from a cubic fit over this window (mm; 0: not).
  double smoothing_window_mm = 30.;
  // Every window (the strain window, its grown and third-order ones, the smoothing's) spans at
  // least this many pixels of each pair's left image where the tube is nearest it: a rig with
  // fewer pixels per mm reads strain over proportionally wider windows (the same pixels, so
  // the same noise) rather than noisier ones (ForImageScale). 0: the windows as given in mm.
  double min_window_px = 33.;
  // A pair's stagger shift is held while each frame's estimate stays within this distance of
  // the shift applied before (the rig taken as unmoved; stagger_hold.h); mm, 0: every frame's
  // own estimate.
  double stagger_hold_mm = 0.15;
  TrackOptions track;
  StrainOptions strain;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("enabled", s.enabled);
    v("reference_frame", s.reference_frame);
    v("grid_step_px", s.grid_step_px);
    v("max_spacing_mm", s.max_spacing_mm);
    v("search_px", s.search_px);
    v("max_incidence_deg", s.max_incidence_deg);
    v("update_lost_fraction", s.update_lost_fraction);
    v("reanchor_load_fraction", s.reanchor_load_fraction);
    v("smoothing_window_mm", s.smoothing_window_mm);
    v("min_window_px", s.min_window_px);
    v("stagger_hold_mm", s.stagger_hold_mm);
    v("track", s.track);
    v("strain", s.strain);
  }
  void Check() const;  // throws OptionError naming the field
  // These options with every window widened by one factor so that the strain window spans
  // min_window_px at `px_per_mm` (the image scale on the tube); unchanged where it already does.
  FieldOptions ForImageScale(double px_per_mm) const;
};

}  // namespace tubescope
