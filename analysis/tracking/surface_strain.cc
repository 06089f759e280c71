#include "analysis/tracking/surface_strain.h"

#include <Eigen/Dense>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace tubescope {
namespace {

// The strain at point i from its neighbours (indices into the points with both positions).
struct StrainInput {
  std::vector<Eigen::Vector3d> X, x;  // reference and current positions
  std::vector<Eigen::Vector2d> sigma;  // hoop, axial displacement sigma (mm); empty: none
  std::vector<int> group;              // the pair of each point; empty: one
};

// The groups other than point i's own among `near` with at least 3 points (each gets an offset
// column); points of smaller groups are dropped from `near`.
std::vector<int> OtherGroups(std::size_t i, const StrainInput& in, std::vector<std::size_t>& near) {
  if (in.group.empty()) return {};
  std::map<int, int> count;
  for (std::size_t k : near) ++count[in.group[k]];
  std::vector<int> others;
  for (const auto& [g, n] : count) {
    if (g != in.group[i] && n >= 3) others.push_back(g);
  }
  std::erase_if(near, [&](std::size_t k) {
    return in.group[k] != in.group[i] &&
           std::find(others.begin(), others.end(), in.group[k]) == others.end();
  });
  return others;
}

// The strains' sigmas at a fit: the displacement noise (the neighbours' mean variance) through
// the least-squares gradient terms; dE_hh ~ dF_hh and dE_aa ~ dF_aa for small strains.
void StrainSigmas(const Eigen::MatrixXd& cov, const std::vector<std::size_t>& near,
                  const StrainInput& in, double window_mm, PointStrain& out) {
  if (in.sigma.empty()) return;
  Eigen::Vector2d var = Eigen::Vector2d::Zero();
  for (std::size_t k : near) var += in.sigma[k].cwiseAbs2() / static_cast<double>(near.size());
  const double c_u = cov(1, 1) / (window_mm * window_mm), c_v = cov(2, 2) / (window_mm * window_mm);
  out.sigma_e_hoop = std::sqrt(var.x() * c_u);
  out.sigma_e_axial = std::sqrt(var.y() * c_v);
  out.sigma_e_shear = 0.5 * std::sqrt(var.x() * c_v + var.y() * c_u);
  // The principal strains' through their derivatives, the three components taken as
  // independent; where e1 = e2 (radius 0) the derivatives' bounds (|d radius| <= the
  // components' own).
  const double half = 0.5 * (out.e_hoop - out.e_axial);
  const double radius = std::max(std::hypot(half, out.e_shear), 1e-12);
  const double dh = 0.5 * half / radius, ds = out.e_shear / radius;
  const double common = 0.25 * (out.sigma_e_hoop * out.sigma_e_hoop +
                                out.sigma_e_axial * out.sigma_e_axial);
  const double spread = dh * dh * (out.sigma_e_hoop * out.sigma_e_hoop +
                                   out.sigma_e_axial * out.sigma_e_axial) +
                        ds * ds * out.sigma_e_shear * out.sigma_e_shear;
  const double cross = dh * (out.sigma_e_hoop * out.sigma_e_hoop -
                             out.sigma_e_axial * out.sigma_e_axial);
  out.sigma_e1 = std::sqrt(std::max(0., common + spread + cross));
  out.sigma_e2 = std::sqrt(std::max(0., common + spread - cross));
}

// `mix`: the other pairs' points join the window with their own offsets; else the point's own
// pair's alone.
PointStrain StrainAt(std::size_t i, const StrainInput& in, const Eigen::Vector3d& axis_point,
                     const Eigen::Vector3d& a, const StrainOptions& o, bool mix) {
  const std::vector<Eigen::Vector3d>& X = in.X;
  const std::vector<Eigen::Vector3d>& x = in.x;
  PointStrain out;
  Eigen::Vector3d n = X[i] - axis_point;
  n -= n.dot(a) * a;
  if (n.norm() < 1e-9) return out;
  n.normalize();
  const Eigen::Vector3d hoop = n.cross(a);
  std::vector<std::size_t> near;
  const double w2 = o.window_mm * o.window_mm;
  for (std::size_t j = 0; j < X.size(); ++j) {
    if ((X[j] - X[i]).squaredNorm() > w2) continue;
    if (mix || in.group.empty() || in.group[j] == in.group[i]) near.push_back(j);
  }
  const std::vector<int> others = mix ? OtherGroups(i, in, near) : std::vector<int>{};
  out.points = static_cast<int>(near.size());
  if (out.points < std::max(o.min_points, 8)) return out;
  const Eigen::Index base = o.quadratic ? 6 : 3;
  const auto cols = base + static_cast<Eigen::Index>(others.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(near.size()), cols);
  Eigen::MatrixXd Y(near.size(), 3);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < near.size(); ++k) {
    const Eigen::Vector3d d = X[near[k]] - X[i];
    const double u = d.dot(hoop) / o.window_mm, v = d.dot(a) / o.window_mm;  // scaled
    const auto row = static_cast<Eigen::Index>(k);
    M.block<1, 3>(row, 0) << 1., u, v;
    if (o.quadratic) M.block<1, 3>(row, 3) << u * u, u * v, v * v;
    for (std::size_t g = 0; g < others.size(); ++g) {
      if (in.group[near[k]] == others[g]) M(row, base + static_cast<Eigen::Index>(g)) = 1.;
    }
    // The displacement: the reference surface's own shape (its curvature, the noise of the
    // reference places) stays out of the fit.
    Y.row(static_cast<Eigen::Index>(k)) = (x[near[k]] - X[near[k]]).transpose();
    centroid += Eigen::Vector2d(u, v) / static_cast<double>(near.size());
  }
  // A window cut by the edge of what was followed: the fit would extrapolate to the point.
  if (centroid.norm() > o.max_offcentre) return out;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  if (qr.rank() < cols) return out;
  const Eigen::MatrixXd cov = (M.transpose() * M).inverse();
  const double full = 4. / static_cast<double>(near.size());
  // A full window's gradient variance is 4 / N (in window units).
  if (cov(1, 1) > o.max_inflation * full || cov(2, 2) > o.max_inflation * full) return out;
  const Eigen::MatrixXd C = qr.solve(Y);  // 6 x 3
  // F = dx/dS = the reference surface's tangents + the displacement's gradient.
  Eigen::Matrix<double, 3, 2> F;
  F.col(0) = hoop + C.row(1).transpose() / o.window_mm;
  F.col(1) = a + C.row(2).transpose() / o.window_mm;
  const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  out.e_hoop = E(0, 0);
  out.e_axial = E(1, 1);
  out.e_shear = E(0, 1);
  const double mean = 0.5 * (out.e_hoop + out.e_axial), half = 0.5 * (out.e_hoop - out.e_axial);
  const double radius = std::hypot(half, out.e_shear);
  out.e1 = mean + radius;
  out.e2 = mean - radius;
  out.angle_rad = 0.5 * std::atan2(2. * out.e_shear, out.e_hoop - out.e_axial);
  StrainSigmas(cov, near, in, o.window_mm, out);
  out.ok = true;
  return out;
}

// The first well-posed fit of: every pair's points with the quadratic terms, then linear only
// (a lopsided window at the edge of the followed region, where the quadratic terms would
// amplify the noise), then the point's own pair's points the same two ways.
PointStrain StrainWithFallbacks(std::size_t i, const StrainInput& in,
                                const Eigen::Vector3d& axis_point, const Eigen::Vector3d& a,
                                const StrainOptions& o) {
  StrainOptions linear = o;
  linear.quadratic = false;
  PointStrain s;
  for (const bool mix : {true, false}) {
    if (!mix && in.group.empty()) break;
    s = StrainAt(i, in, axis_point, a, o, mix);
    if (!s.ok && o.quadratic && o.linear_fallback) s = StrainAt(i, in, axis_point, a, linear, mix);
    if (s.ok) return s;
  }
  return s;
}

}  // namespace

void StrainOptions::Check() const {
  options::ExpectPositive("window_mm", window_mm);
  options::ExpectInRange("min_points", min_points, 8, 100000);
  options::ExpectInRange("max_offcentre", max_offcentre, 0., 1.);
  options::ExpectInRange("max_inflation", max_inflation, 1., 1000.);
}

std::vector<PointStrain> SurfaceStrains(
    const std::vector<std::optional<Eigen::Vector3d>>& reference,
    const std::vector<std::optional<Eigen::Vector3d>>& current, const Eigen::Vector3d& axis_point,
    const Eigen::Vector3d& axis, const StrainOptions& o,
    const std::vector<Eigen::Vector2d>& sigma_mm, const std::vector<int>& group) {
  o.Check();
  StrainInput in;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < reference.size() && i < current.size(); ++i) {
    if (!reference[i] || !current[i]) continue;
    in.X.push_back(*reference[i]);
    in.x.push_back(*current[i]);
    if (i < sigma_mm.size()) in.sigma.push_back(sigma_mm[i]);
    if (i < group.size()) in.group.push_back(group[i]);
    index.push_back(i);
  }
  if (in.sigma.size() != in.X.size()) in.sigma.clear();
  if (in.group.size() != in.X.size()) in.group.clear();
  std::vector<PointStrain> out(reference.size());
  const Eigen::Vector3d a = axis.normalized();
  cv::parallel_for_(cv::Range(0, static_cast<int>(in.X.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      const auto i = static_cast<std::size_t>(k);
      out[index[i]] = StrainWithFallbacks(i, in, axis_point, a, o);
    }
  });
  return out;
}

}  // namespace tubescope
