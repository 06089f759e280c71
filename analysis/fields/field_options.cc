#include "analysis/fields/field_options.h"

namespace tubescope {

void FieldOptions::Check() const {
  if (reference_frame) options::ExpectNonNegative("reference_frame", *reference_frame);
  options::ExpectInRange("grid_step_px", grid_step_px, 2, 500);
  options::ExpectInRange("max_spacing_mm", max_spacing_mm, 0., 1000.);
  options::ExpectInRange("search_px", search_px, 0, 500);
  options::ExpectInRange("max_incidence_deg", max_incidence_deg, 1., 89.);
  options::ExpectInRange("update_lost_fraction", update_lost_fraction, 0., 1.);
  options::ExpectInRange("reanchor_load_fraction", reanchor_load_fraction, 0., 1.);
  options::ExpectInRange("smoothing_window_mm", smoothing_window_mm, 0., 1e4);
  options::ExpectInRange("min_window_px", min_window_px, 0., 1e4);
  options::ExpectInRange("stagger_hold_mm", stagger_hold_mm, 0., 100.);
  options::CheckWithin("track", track);
  options::CheckWithin("strain", strain);
}

FieldOptions FieldOptions::ForImageScale(double px_per_mm) const {
  FieldOptions o = *this;
  if (min_window_px <= 0. || !(px_per_mm > 0.)) return o;
  const double k = min_window_px / (px_per_mm * strain.window_mm);
  if (k <= 1.) return o;
  o.strain.window_mm *= k;
  o.strain.max_window_mm *= k;
  o.strain.cubic_window_mm *= k;
  o.smoothing_window_mm *= k;
  return o;
}

}  // namespace tubescope
