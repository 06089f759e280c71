// Robust circle fit in a plane (paper 002 eq. 14-16, with the geometric distance instead of
// the algebraic one): Kasa start, Ceres with a Huber loss, then rounds that leave out points
// farther than max(trim_sigma * 1.4826 * MAD, trim_floor_mm) from the circle.
#pragma once

#include <Eigen/Core>

#include <span>
#include <string>
#include <vector>

#include "core/util/options.h"

namespace tubescope {

struct CircleFitOptions {
  double huber_mm = 0.5;  // 0 = plain least squares
  int trim_rounds = 2;
  double trim_sigma = 3.0;
  double trim_floor_mm = 0.5;
  std::size_t min_points = 20;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("huber_mm", s.huber_mm);
    v("trim_rounds", s.trim_rounds);
    v("trim_sigma", s.trim_sigma);
    v("trim_floor_mm", s.trim_floor_mm);
    v("min_points", s.min_points);
  }
  void Check() const;
};

struct CircleFit {
  bool ok = false;
  std::string message;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius_mm = 0.;
  double rms_mm = 0.;  // of the points kept in the last round
  std::size_t points_used = 0;
  // [(J^T J)^-1] of the radius over the points kept: independent point noise sigma
  // gives the radius a variance sigma^2 * this (1 / n on a whole circle, more on an arc).
  double radius_variance_factor = 0.;
};

// Algebraic (Kasa) circle fit, x² + y² = 2ax + 2by + c, accumulated point by point: the
// start of the circle, cylinder and stagger fits.
class KasaCircle {
 public:
  void Add(const Eigen::Vector2d& p) {
    const Eigen::Vector3d row(p.x(), p.y(), 1.);
    a_ += row * row.transpose();
    b_ += row * (p.x() * p.x() + p.y() * p.y());
  }
  // Centre x, y and radius; the squared radius is at least `min_radius_squared`.
  Eigen::Vector3d Solve(double min_radius_squared = 1e-6) const;

 private:
  Eigen::Matrix3d a_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
};

// `weights` (empty, or one per point): each residual times its weight (the fit weights,
// sigma_weights.h); the trimming and rms_mm stay geometric (unweighted mm). !ok with the reason
// when too few points are left.
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points,
                    const CircleFitOptions& options = {}, std::span<const double> weights = {});

}  // namespace tubescope
