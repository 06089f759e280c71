// Strain of the tube's surface from its tracked material points: at each point, the points of
// the reference frame within a strain window (mm, on the reference surface) give the surface's
// deformation gradient by a least-squares fit of their displacements over their reference
// positions in the point's tangent plane (linear plus quadratic terms; fitting the displacement
// keeps the tube's own curvature out of the gradient), F = the reference tangents + the
// displacement's gradient, and from it the Green-Lagrange strain in the reference surface's hoop /
// axial basis. Hoop runs along increasing angle about the axis, n x a (n the outward normal, a the
// axis); axial along a.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

struct StrainOptions {
  double window_mm = 20.;  // radius of the strain window on the reference surface
  int min_points = 10;     // fewer tracked neighbours in the window: no strain there
  // The neighbours' centroid farther from the point than this (in windows): the window is cut
  // by the edge of the followed region and the fit would extrapolate; no strain there.
  double max_offcentre = 0.25;
  // A fit whose gradient terms are this many times noisier than a full window's (the points
  // bunched, an offset column nearly collinear with the gradient) is ill-posed: no strain.
  double max_inflation = 1.5;
  // The displacement fitted with linear and quadratic terms (a bulge's curvature stays out of
  // the gradient where the window is lopsided) or linear ones only.
  bool quadratic = true;
  bool linear_fallback = true;  // where the quadratic fit is ill-posed, the linear one
  // The third-order part of the displacement, from a cubic fit over this wider window (mm),
  // is taken out before the quadratic fit: a bulge's flank then biases the gradient far less
  // for about the same noise. 0 (or not wider than the window): not.
  double cubic_window_mm = 50.;
  // Where a point's hoop or axial strain sigma at the window exceeds this (mm/mm), its window
  // grows, up to `max_window_mm`, to bring it there: a noisier place (a steep view, the edge of
  // what was followed) is read over a wider gauge rather than noisier. 0: the window alone.
  double sigma_target = 1.2e-4;
  double max_window_mm = 32.;
  // The grown window's reading is kept only within this many of the window's sigmas of the
  // window's own (a strain that varies across the wider window, a bulge, keeps the window).
  double grow_consistency = 2.;
  // Where the window's fit leaves residuals larger than the points' own sigmas explain (a shape
  // the polynomial cannot follow, points noisier than stated), the strain's sigmas are widened
  // by the square root of the ratio (residual variance over the points' mean variance, per hoop
  // and axial component, at least 1). The window's growth reads the unwidened sigmas.
  bool widen_by_misfit = true;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("window_mm", s.window_mm);
    v("min_points", s.min_points);
    v("max_offcentre", s.max_offcentre);
    v("max_inflation", s.max_inflation);
    v("quadratic", s.quadratic);
    v("linear_fallback", s.linear_fallback);
    v("cubic_window_mm", s.cubic_window_mm);
    v("sigma_target", s.sigma_target);
    v("max_window_mm", s.max_window_mm);
    v("grow_consistency", s.grow_consistency);
    v("widen_by_misfit", s.widen_by_misfit);
  }
  void Check() const;  // throws OptionError naming the field
};

struct PointStrain {
  bool ok = false;                                 // enough neighbours, a well-posed fit
  double e_hoop = 0., e_axial = 0., e_shear = 0.;  // Green-Lagrange; e_shear the tensor term
  double e1 = 0., e2 = 0., angle_rad = 0.;         // principal (e1 >= e2), e1's angle from hoop
  // Standard deviations from the points' displacement noise through the window's fit (0 when
  // no noise was given), widened by the fit's misfit (StrainOptions::widen_by_misfit).
  double sigma_e_hoop = 0., sigma_e_axial = 0., sigma_e_shear = 0.;
  double sigma_e1 = 0., sigma_e2 = 0.;  // through e1, e2's derivatives (components independent)
  // The fit's residual variance over the points' stated variance, hoop and axial (>= 1).
  double misfit_hoop = 1., misfit_axial = 1.;
  int points = 0;         // neighbours used (the point itself included)
  double window_mm = 0.;  // the strain window it was read over (mm)
};

// One value per material point (`reference` and `current` index the same points; none where a
// point was not followed). `axis_point`, `axis` (unit): the specimen's axis at the reference.
// `sigma_mm` (optional, one per point): the standard deviation of its displacement along hoop
// and axial (mm), taken as independent between points; the strains' sigmas follow from it.
// `group` (optional, one per point): which stereo pair measured it. A window holding several
// pairs' points fits each further pair's own offset (translation) beside the shared gradient,
// so a residual shift between the pairs (the stagger correction's error) leaves the strain.
std::vector<PointStrain> SurfaceStrains(
    const std::vector<std::optional<Eigen::Vector3d>>& reference,
    const std::vector<std::optional<Eigen::Vector3d>>& current, const Eigen::Vector3d& axis_point,
    const Eigen::Vector3d& axis, const StrainOptions& options = {},
    const std::vector<Eigen::Vector2d>& sigma_mm = {}, const std::vector<int>& group = {});

// Per point (`reference`, `current` as above; zero where not followed): the shift (mm) that
// undoes the smoothing of a curved displacement by the first-order subsets that tracked it. A
// subset's match reads the displacement averaged over its footprint on the surface, to second
// order u + 1/2 M:grad^2 u (M the footprint's second moments, mm^2: `subset_variance_px2`, the
// subset's second moment per image axis, through the left image's px per mm about the point from
// `left_px`, each point's place in its pair's left reference image), so the place read is moved
// by -1/2 M:grad^2 u, grad^2 u at the point from a cubic fit of its own pair's (`group`)
// displacements over `window_mm`. Zero where that window is cut or the fit ill-posed.
std::vector<Eigen::Vector3d> SubsetSmoothingShifts(
    const std::vector<std::optional<Eigen::Vector3d>>& reference,
    const std::vector<std::optional<Eigen::Vector3d>>& current, const Eigen::Vector3d& axis_point,
    const Eigen::Vector3d& axis, const std::vector<Eigen::Vector2d>& left_px,
    double subset_variance_px2, double window_mm, const std::vector<int>& group);

}  // namespace tubescope
