// Cylinder fit (paper 002 eq. 17-18) with Ceres: unit axis s kept on the sphere (manifold),
// a point on the axis, radius R; residual = distance of a point from the axis - R; robust
// (Huber) loss; started from PCA of the cloud and a circle fit of the points projected on the
// plane perpendicular to the PCA axis.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

struct CylinderStart {
  Eigen::Vector3d axis, point;  // a point on the axis
  double radius_mm = 0.;
};

// What the caller knows before a fit (not an option of a run: not stored).
struct CylinderPrior {
  // Start of the iterations; without one, PCA of the cloud plus a circle fit (good for tall
  // cylinders such as our specimens, not for short ones).
  std::optional<CylinderStart> start;
  // The fitted direction is flipped to agree with this (e.g. the rig's up_world); zero = leave
  // as found.
  Eigen::Vector3d prefer_direction = Eigen::Vector3d::Zero();
};

struct CylinderFitOptions {
  double huber_mm = 1.0;  // Huber loss scale; 0 = plain least squares
  int max_iterations = 400;
  std::size_t max_points = 60000;  // the fit uses an even subsample of at most this many
  // After a fit, points farther than max(trim_sigma * 1.4826 * MAD, trim_floor_mm) from the
  // surface are left out and the fit is redone (stereo clouds carry streaks at silhouettes).
  int trim_rounds = 2;
  double trim_sigma = 3.0;
  double trim_floor_mm = 0.5;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("huber_mm", s.huber_mm);
    v("max_iterations", s.max_iterations);
    v("max_points", s.max_points);
    v("trim_rounds", s.trim_rounds);
    v("trim_sigma", s.trim_sigma);
    v("trim_floor_mm", s.trim_floor_mm);
  }
  void Check() const;
};

struct CylinderFit {
  bool ok = false;
  std::string message;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();  // unit
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the axis, nearest the cloud's centroid
  double radius_mm = 0.;
  double rms_mm = 0.;  // RMS of the residuals of the points used in the last round
  int iterations = 0;
  std::size_t points_used = 0;  // in the last round (after trimming)
};

// `sigma` (empty, or one per point): each point weighted by median sigma / sigma (the fit
// weights, sigma_weights.h); the trimming and rms_mm stay geometric (unweighted mm).
CylinderFit FitCylinder(const std::vector<Eigen::Vector3f>& points,
                        const CylinderFitOptions& options = {}, std::span<const float> sigma = {},
                        const CylinderPrior& prior = {});

}  // namespace tubescope
