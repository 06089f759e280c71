// The truth of a material point's motion: the simulator paints the speckle in material
// coordinates (theta, h) (scene.h: material point (theta, h) sits at Specimen::SurfacePoint), so
// a material point's position at any frame, its displacement from the reference frame and the
// Green-Lagrange strain of the surface around it follow from the two frames' specimens.
#pragma once

#include <Eigen/Core>

#include <optional>

#include "acquisition/sim/scene.h"
#include "acquisition/sim/sim_camera.h"

namespace tubescope::sim {

// Displacement (world, mm) of material point (theta, h) from `reference` to `current`.
Eigen::Vector3d MaterialDisplacement(const Specimen& reference, const Specimen& current,
                                     double theta, double h);

// The surface's Green-Lagrange strain at material point (theta, h), in the reference surface's
// orthonormal basis: hoop (along increasing theta) and axial (the material line of constant
// theta, made perpendicular to hoop): E = (F^T F - I) / 2 restricted to the surface, from the
// map's derivatives (central differences of 1e-4 rad and 0.05 mm). e_shear is the tensor
// component (half the engineering shear). Dimensionless.
struct SurfaceStrain {
  double e_hoop = 0., e_axial = 0., e_shear = 0.;
  // Principal values (e1 >= e2) and the angle of e1 from the hoop direction towards axial (rad).
  double e1 = 0., e2 = 0., angle_rad = 0.;
};
SurfaceStrain MaterialStrain(const Specimen& reference, const Specimen& current, double theta,
                             double h);

// The material point a pixel of `camera` sees on `specimen` where the surface faces the camera
// within `max_incidence_deg` and the pixels `r` away (the corners of a subset of radius r) see
// the tube too: its material coordinates (theta, h). Nullopt elsewhere.
struct SeenPoint {
  double theta = 0., h = 0.;
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
};
std::optional<SeenPoint> SeenMaterialPoint(const SimCamera& camera, const Specimen& specimen,
                                           const Eigen::Vector2d& pixel, int r,
                                           double max_incidence_deg = 60.);
// Whether `camera` sees the surface at world point p of `specimen` (material height h) within
// `max_incidence_deg` of its normal.
bool FacesCamera(const SimCamera& camera, const Specimen& specimen, const Eigen::Vector3d& p,
                 double h, double max_incidence_deg);

// Principal values and angle of a 2D strain tensor given in the hoop/axial basis.
void Principal(SurfaceStrain& s);

}  // namespace tubescope::sim
