#include "analysis/tracking/surface_strain.h"

#include <Eigen/Dense>

#include <cmath>

namespace tubescope {
namespace {

// The strain at point i from its neighbours (indices into the points with both positions).
PointStrain StrainAt(std::size_t i, const std::vector<Eigen::Vector3d>& X,
                     const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& axis_point,
                     const Eigen::Vector3d& a, const StrainOptions& o) {
  PointStrain out;
  Eigen::Vector3d n = X[i] - axis_point;
  n -= n.dot(a) * a;
  if (n.norm() < 1e-9) return out;
  n.normalize();
  const Eigen::Vector3d hoop = n.cross(a);
  std::vector<std::size_t> near;
  const double w2 = o.window_mm * o.window_mm;
  for (std::size_t j = 0; j < X.size(); ++j) {
    if ((X[j] - X[i]).squaredNorm() <= w2) near.push_back(j);
  }
  out.points = static_cast<int>(near.size());
  if (out.points < std::max(o.min_points, 8)) return out;
  Eigen::MatrixXd M(near.size(), 6);
  Eigen::MatrixXd Y(near.size(), 3);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < near.size(); ++k) {
    const Eigen::Vector3d d = X[near[k]] - X[i];
    const double u = d.dot(hoop) / o.window_mm, v = d.dot(a) / o.window_mm;  // scaled
    M.row(static_cast<Eigen::Index>(k)) << 1., u, v, u * u, u * v, v * v;
    Y.row(static_cast<Eigen::Index>(k)) = (x[near[k]] - x[i]).transpose();
    centroid += Eigen::Vector2d(u, v) / static_cast<double>(near.size());
  }
  // A window cut by the edge of what was followed: the fit would extrapolate to the point.
  if (centroid.norm() > o.max_offcentre) return out;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  if (qr.rank() < 6) return out;
  const Eigen::MatrixXd C = qr.solve(Y);  // 6 x 3
  Eigen::Matrix<double, 3, 2> F;
  F.col(0) = C.row(1).transpose() / o.window_mm;
  F.col(1) = C.row(2).transpose() / o.window_mm;
  const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  out.e_hoop = E(0, 0);
  out.e_axial = E(1, 1);
  out.e_shear = E(0, 1);
  const double mean = 0.5 * (out.e_hoop + out.e_axial), half = 0.5 * (out.e_hoop - out.e_axial);
  const double radius = std::hypot(half, out.e_shear);
  out.e1 = mean + radius;
  out.e2 = mean - radius;
  out.angle_rad = 0.5 * std::atan2(2. * out.e_shear, out.e_hoop - out.e_axial);
  out.ok = true;
  return out;
}

}  // namespace

void StrainOptions::Check() const {
  options::ExpectPositive("window_mm", window_mm);
  options::ExpectInRange("min_points", min_points, 8, 100000);
  options::ExpectInRange("max_offcentre", max_offcentre, 0., 1.);
}

std::vector<PointStrain> SurfaceStrains(
    const std::vector<std::optional<Eigen::Vector3d>>& reference,
    const std::vector<std::optional<Eigen::Vector3d>>& current, const Eigen::Vector3d& axis_point,
    const Eigen::Vector3d& axis, const StrainOptions& o) {
  o.Check();
  std::vector<Eigen::Vector3d> X, x;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < reference.size() && i < current.size(); ++i) {
    if (!reference[i] || !current[i]) continue;
    X.push_back(*reference[i]);
    x.push_back(*current[i]);
    index.push_back(i);
  }
  std::vector<PointStrain> out(reference.size());
  const Eigen::Vector3d a = axis.normalized();
  for (std::size_t k = 0; k < X.size(); ++k) out[index[k]] = StrainAt(k, X, x, axis_point, a, o);
  return out;
}

}  // namespace tubescope
