#include "acquisition/sim/material_truth.h"

#include <Eigen/Dense>

#include <cmath>

namespace tubescope::sim {
namespace {

constexpr double kDTheta = 1e-4, kDh = 0.05;

// The covariant base vectors dX/dtheta and dX/dh at (theta, h).
Eigen::Matrix<double, 3, 2> Tangents(const Specimen& s, double theta, double h) {
  Eigen::Matrix<double, 3, 2> t;
  t.col(0) =
      (s.SurfacePoint(theta + kDTheta, h) - s.SurfacePoint(theta - kDTheta, h)) / (2. * kDTheta);
  t.col(1) = (s.SurfacePoint(theta, h + kDh) - s.SurfacePoint(theta, h - kDh)) / (2. * kDh);
  return t;
}

}  // namespace

Eigen::Vector3d MaterialDisplacement(const Specimen& reference, const Specimen& current,
                                     double theta, double h) {
  return current.SurfacePoint(theta, h) - reference.SurfacePoint(theta, h);
}

void Principal(SurfaceStrain& s) {
  const double mean = 0.5 * (s.e_hoop + s.e_axial), half = 0.5 * (s.e_hoop - s.e_axial);
  const double radius = std::hypot(half, s.e_shear);
  s.e1 = mean + radius;
  s.e2 = mean - radius;
  s.angle_rad = 0.5 * std::atan2(2. * s.e_shear, s.e_hoop - s.e_axial);
}

SurfaceStrain MaterialStrain(const Specimen& reference, const Specimen& current, double theta,
                             double h) {
  const Eigen::Matrix<double, 3, 2> A = Tangents(reference, theta, h);
  const Eigen::Matrix<double, 3, 2> a = Tangents(current, theta, h);
  // The strain in the convected (theta, h) coordinates, then in the reference's orthonormal
  // basis Q (A = Q C): E = C^-T (a^T a - A^T A) C^-1 / 2.
  const Eigen::Vector3d hoop = A.col(0).normalized();
  const Eigen::Vector3d axial = (A.col(1) - A.col(1).dot(hoop) * hoop).normalized();
  Eigen::Matrix2d C;
  C << A.col(0).dot(hoop), A.col(1).dot(hoop), A.col(0).dot(axial), A.col(1).dot(axial);
  const Eigen::Matrix2d Ci = C.inverse();
  const Eigen::Matrix2d E = 0.5 * Ci.transpose() * (a.transpose() * a - A.transpose() * A) * Ci;
  SurfaceStrain s;
  s.e_hoop = E(0, 0);
  s.e_axial = E(1, 1);
  s.e_shear = E(0, 1);
  Principal(s);
  return s;
}

bool FacesCamera(const SimCamera& camera, const Specimen& specimen, const Eigen::Vector3d& p,
                 double h, double max_incidence_deg) {
  const Eigen::Vector3d n = (p - specimen.AxisPoint(h)).normalized();
  return n.dot((camera.center_world() - p).normalized()) >=
         std::cos(max_incidence_deg * M_PI / 180.);
}

std::optional<SeenPoint> SeenMaterialPoint(const SimCamera& camera, const Specimen& specimen,
                                           const Eigen::Vector2d& pixel, int r,
                                           double max_incidence_deg) {
  auto hit = [&](double x, double y) -> std::optional<Eigen::Vector3d> {
    const Eigen::Vector3d d = camera.T_world_cam.linear() * camera.intrinsics.PixelRay({x, y});
    const Ray ray{camera.center_world(), d.normalized()};
    const auto t = specimen.Intersect(ray, 1e5);
    if (!t) return std::nullopt;
    return ray.origin + *t * ray.dir;
  };
  for (const double dx : {-r, r}) {
    for (const double dy : {-r, r}) {
      if (!hit(pixel.x() + dx, pixel.y() + dy)) return std::nullopt;
    }
  }
  const auto p = hit(pixel.x(), pixel.y());
  if (!p) return std::nullopt;
  SeenPoint m;
  m.world = *p;
  specimen.Implicit(*p, &m.theta, &m.h);
  if (!FacesCamera(camera, specimen, *p, m.h, max_incidence_deg)) return std::nullopt;
  return m;
}

}  // namespace tubescope::sim
