#include "acquisition/sim/sim_camera.h"

#include <Eigen/LU>
#include <cmath>

namespace tubescope::sim {

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0., cx, 0., fy, cy, 0., 0., 1.;
  return k;
}

Eigen::Vector2d Intrinsics::Distort(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  const auto [k1, k2, p1, p2, k3] = dist;
  const double r2 = x * x + y * y;
  const double radial = 1. + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2. * p1 * x * y + p2 * (r2 + 2. * x * x),
          y * radial + p1 * (r2 + 2. * y * y) + 2. * p2 * x * y};
}

Eigen::Vector2d Intrinsics::Undistort(const Eigen::Vector2d& target) const {
  const auto [k1, k2, p1, p2, k3] = dist;
  Eigen::Vector2d p = target;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d residual = Distort(p) - target;
    if (residual.squaredNorm() < 1e-30) break;
    const double x = p.x(), y = p.y();
    const double r2 = x * x + y * y;
    const double radial = 1. + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dr = 2. * k1 + 4. * k2 * r2 + 6. * k3 * r2 * r2;  // d(radial)/d(r2) * 2
    Eigen::Matrix2d J;
    J(0, 0) = radial + dr * x * x + 2. * p1 * y + 6. * p2 * x;
    J(0, 1) = dr * x * y + 2. * p1 * x + 2. * p2 * y;
    J(1, 0) = J(0, 1);
    J(1, 1) = radial + dr * y * y + 6. * p1 * y + 2. * p2 * x;
    p -= J.inverse() * residual;
  }
  return p;
}

Eigen::Vector2d Intrinsics::Project(const Eigen::Vector3d& p_cam) const {
  const Eigen::Vector2d d = Distort({p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z()});
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector3d Intrinsics::PixelRay(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d u = Undistort({(pixel.x() - cx) / fx, (pixel.y() - cy) / fy});
  return Eigen::Vector3d(u.x(), u.y(), 1.).normalized();
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = center;
  return T;
}

}  // namespace tubescope::sim
