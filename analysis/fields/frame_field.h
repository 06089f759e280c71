// One frame's displacement and strain field (docs/tracking.md): per material point its place at
// the reference frame and now, in the specimen frame of the reference frame (mm), its
// displacement as radial / tangential / axial components, and the surface's Green-Lagrange
// strain there in the hoop / axial basis, each with its standard deviation. A value that could
// not be measured (a point lost, a strain window too empty) is NaN, never a guess. Stored as
// results/fields/NNNNNN.field (the layout in docs/record-format.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/fields/stagger_hold.h"
#include "analysis/tracking/subset_tracker.h"

namespace tubescope {

// One camera's chain state of a material point (the resume state after reference updates).
struct TrackLink {
  // The point's place in the image its subset is taken from (px; NaN: dropped or unknown) and
  // that place's standard deviation carried from earlier links (px).
  double anchor_x_px = 0., anchor_y_px = 0.;
  double chain_sigma_u_px = 0., chain_sigma_v_px = 0.;
  double sigma_u_px = 0., sigma_v_px = 0.;  // this frame's match, chain included (NaN: lost)
};

struct FieldPoint {
  int id = 0;    // the material point, the same in every frame of a reference
  int pair = 0;  // the stereo pair that follows it (index into rig.yaml's pairs)
  // At the reference frame (specimen frame of the reference, mm): x, y (height), z, and the
  // angle from X towards Z in [0, 360) degrees.
  double x_ref = 0., y_ref = 0., z_ref = 0., angle_deg = 0.;
  double left_x_px = 0., left_y_px = 0.;  // its subset's centre in the pair's left reference image
  double x = 0., y = 0., z = 0.;          // now (NaN: not followed in this frame)
  double u_radial_mm = 0., u_tangential_mm = 0., u_axial_mm = 0.;
  double sigma_u_radial_mm = 0., sigma_u_tangential_mm = 0., sigma_u_axial_mm = 0.;
  // Green-Lagrange (mm/mm; e_shear the tensor component), principal e1 >= e2, e1's angle from
  // the hoop direction (degrees), and the engineering hoop strain sqrt(1 + 2 e_hoop) - 1.
  double e_hoop = 0., e_axial = 0., e_shear = 0., e1 = 0., e2 = 0., e_angle_deg = 0.;
  double e_hoop_engineering = 0.;
  double sigma_e_hoop = 0., sigma_e_axial = 0., sigma_e_shear = 0.;
  double sigma_e1 = 0., sigma_e2 = 0.;
  double strain_window_mm = 0.;            // the strain window's radius it was read over (mm)
  double zncc_left = 0., zncc_right = 0.;  // the match in each camera (NaN: lost there)
  // Where each camera's track starts in the next frame (the resume state).
  SubsetWarp seed_left, seed_right;
  TrackLink link_left, link_right;

  bool followed() const;  // a position in this frame
  bool has_strain() const;
};

// One camera's tracking in a frame.
struct CameraFieldStats {
  std::string camera;
  int tracked = 0, lost = 0;
  double median_zncc = 0.;
  int reference_frame = 0;  // the frame its subsets are taken from (the reference, or an update's)
};

struct FrameField {
  int frame = 0;
  int reference_frame = 0;
  // Since the reference: how often a pair's reference moved to a later frame because too many
  // points were lost, and how often a pair returned to the reference at a zero-load frame.
  int reference_updates = 0, reanchors = 0;
  std::vector<FieldPoint> points;
  std::vector<CameraFieldStats> cameras;
  // The stagger shift applied to each pair's points (HoldShifts); none: a field file written
  // before it was stored, whose shifts were each frame's own estimates.
  std::optional<std::vector<AppliedShift>> shifts;

  int followed() const;     // points with a position
  int with_strain() const;  // points with a strain
  // The point with the largest hoop strain (none when no point has a strain).
  const FieldPoint* PeakHoop() const;
};

// The value columns an export writes, in order (name, unit, the member), beside `frame`,
// `point` and `pair`.
struct FieldColumn {
  const char* name;
  const char* unit;  // "mm", "deg", "px", "1" (dimensionless)
  double FieldPoint::*member;
  bool since_v14 = false;  // added later (v14 or after): a field file without it reads it as NaN
};
const std::vector<FieldColumn>& FieldColumns();

// Writes atomically (temporary name, then renamed); Error naming the file on failure.
void WriteFieldFile(const std::filesystem::path& file, const FrameField& field);
// InputError naming the file and what was expected when it is not a field file of this layout.
FrameField ReadFieldFile(const std::filesystem::path& file);

}  // namespace tubescope
