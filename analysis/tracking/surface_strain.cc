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
  std::vector<Eigen::Vector3d> X, x;   // reference and current positions
  std::vector<Eigen::Vector2d> sigma;  // hoop, axial displacement sigma (mm); empty: none
  std::vector<int> group;              // the pair of each point; empty: one
  std::vector<Eigen::Vector2d> px;     // each point's place in its pair's left image; empty: none
};

// The points with both positions (and their other inputs where given for every point), and
// their indices into the inputs.
StrainInput Followed(const std::vector<std::optional<Eigen::Vector3d>>& reference,
                     const std::vector<std::optional<Eigen::Vector3d>>& current,
                     const std::vector<Eigen::Vector2d>& sigma_mm, const std::vector<int>& group,
                     const std::vector<Eigen::Vector2d>& px, std::vector<std::size_t>& index) {
  StrainInput in;
  for (std::size_t i = 0; i < reference.size() && i < current.size(); ++i) {
    if (!reference[i] || !current[i]) continue;
    in.X.push_back(*reference[i]);
    in.x.push_back(*current[i]);
    if (i < sigma_mm.size()) in.sigma.push_back(sigma_mm[i]);
    if (i < group.size()) in.group.push_back(group[i]);
    if (i < px.size()) in.px.push_back(px[i]);
    index.push_back(i);
  }
  if (in.sigma.size() != in.X.size()) in.sigma.clear();
  if (in.group.size() != in.X.size()) in.group.clear();
  if (in.px.size() != in.X.size()) in.px.clear();
  return in;
}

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

// The strains' sigmas at a fit: `var_hoop`, `var_axial` the gradient terms' absolute
// covariances (mm^2 per window^2) of the displacement's hoop and axial components;
// dE_hh ~ dF_hh and dE_aa ~ dF_aa for small strains.
// The principal strains' sigmas from the components', through their derivatives, the three
// components taken as independent; where e1 = e2 (radius 0) the derivatives' bounds (|d radius|
// <= the components' own).
void PrincipalSigmas(PointStrain& out) {
  const double half = 0.5 * (out.e_hoop - out.e_axial);
  const double radius = std::max(std::hypot(half, out.e_shear), 1e-12);
  const double dh = 0.5 * half / radius, ds = out.e_shear / radius;
  const double common =
      0.25 * (out.sigma_e_hoop * out.sigma_e_hoop + out.sigma_e_axial * out.sigma_e_axial);
  const double spread =
      dh * dh * (out.sigma_e_hoop * out.sigma_e_hoop + out.sigma_e_axial * out.sigma_e_axial) +
      ds * ds * out.sigma_e_shear * out.sigma_e_shear;
  const double cross =
      dh * (out.sigma_e_hoop * out.sigma_e_hoop - out.sigma_e_axial * out.sigma_e_axial);
  out.sigma_e1 = std::sqrt(std::max(0., common + spread + cross));
  out.sigma_e2 = std::sqrt(std::max(0., common + spread - cross));
}

void StrainSigmas(const Eigen::MatrixXd& var_hoop, const Eigen::MatrixXd& var_axial,
                  double window_mm, PointStrain& out) {
  const double w2 = window_mm * window_mm;
  out.sigma_e_hoop = std::sqrt(var_hoop(1, 1) / w2);
  out.sigma_e_axial = std::sqrt(var_axial(2, 2) / w2);
  out.sigma_e_shear = 0.5 * std::sqrt((var_hoop(2, 2) + var_axial(1, 1)) / w2);
  PrincipalSigmas(out);
}

// The sigmas widened by the fit's misfit: the hoop and axial components by the square roots of
// their ratios, the shear (half the hoop gradient along the axis and half the axial one along
// the hoop) by that of their mean, the principal strains through them.
void WidenByMisfit(PointStrain& s) {
  s.sigma_e_hoop *= std::sqrt(s.misfit_hoop);
  s.sigma_e_axial *= std::sqrt(s.misfit_axial);
  s.sigma_e_shear *= std::sqrt(0.5 * (s.misfit_hoop + s.misfit_axial));
  PrincipalSigmas(s);
}

// A point's strain window: its neighbours (indices into the points with both positions), their
// reference offsets in the point's tangent plane (hoop, axial; in windows) and displacements.
struct Window {
  std::vector<std::size_t> near;
  std::vector<int> others;  // the other pairs' groups, each with its offset column
  std::vector<Eigen::Vector2d> uv;
  Eigen::MatrixXd Y;  // N x 3 displacements (mm)
  Eigen::Vector3d hoop, axis;
};

// The window of point i, or nullopt where the point has no hoop direction, too few neighbours
// or a lopsided window (cut by the edge of what was followed: the fit would extrapolate).
// `mix`: the other pairs' points join the window with their own offsets; else the point's own
// pair's alone.
std::optional<Window> GatherWindow(std::size_t i, const StrainInput& in,
                                   const Eigen::Vector3d& axis_point, const Eigen::Vector3d& a,
                                   const StrainOptions& o, bool mix, PointStrain& out) {
  Eigen::Vector3d n = in.X[i] - axis_point;
  n -= n.dot(a) * a;
  if (n.norm() < 1e-9) return std::nullopt;
  Window w;
  w.hoop = n.normalized().cross(a);
  w.axis = a;
  const double w2 = o.window_mm * o.window_mm;
  for (std::size_t j = 0; j < in.X.size(); ++j) {
    if ((in.X[j] - in.X[i]).squaredNorm() > w2) continue;
    if (mix || in.group.empty() || in.group[j] == in.group[i]) w.near.push_back(j);
  }
  if (mix) w.others = OtherGroups(i, in, w.near);
  out.points = static_cast<int>(w.near.size());
  if (out.points < std::max(o.min_points, 8)) return std::nullopt;
  w.Y.resize(static_cast<Eigen::Index>(w.near.size()), 3);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < w.near.size(); ++k) {
    const Eigen::Vector3d d = in.X[w.near[k]] - in.X[i];
    w.uv.emplace_back(d.dot(w.hoop) / o.window_mm, d.dot(a) / o.window_mm);
    // The displacement: the reference surface's own shape (its curvature, the noise of the
    // reference places) stays out of the fit.
    w.Y.row(static_cast<Eigen::Index>(k)) = (in.x[w.near[k]] - in.X[w.near[k]]).transpose();
    centroid += w.uv.back() / static_cast<double>(w.near.size());
  }
  if (centroid.norm() > o.max_offcentre) return std::nullopt;
  return w;
}

// The least-squares fit of a window's displacements by a polynomial of `order` (1-3) in (u, v)
// plus the other pairs' offsets: coefficients (terms x 3 world components; rows 1 and 2 the
// gradient along hoop and axial, per window) and the coefficients' covariance for the
// displacement's hoop and axial components (mm^2; zero without the points' sigmas).
struct WindowFit {
  Eigen::MatrixXd C, cov_hoop, cov_axial;
  Eigen::Vector2d misfit{1., 1.};  // residual over stated variance, hoop and axial (>= 1)
};

Eigen::Index Terms(int order) { return order == 1 ? 3 : order == 2 ? 6 : 10; }

Eigen::MatrixXd Design(const Window& w, const StrainInput& in, int order) {
  const Eigen::Index base = Terms(order);
  const auto rows = static_cast<Eigen::Index>(w.near.size());
  Eigen::MatrixXd M =
      Eigen::MatrixXd::Zero(rows, base + static_cast<Eigen::Index>(w.others.size()));
  for (Eigen::Index k = 0; k < rows; ++k) {
    const std::size_t j = static_cast<std::size_t>(k);
    const double u = w.uv[j].x(), v = w.uv[j].y();
    M.block<1, 3>(k, 0) << 1., u, v;
    if (order >= 2) M.block<1, 3>(k, 3) << u * u, u * v, v * v;
    if (order >= 3) M.block<1, 4>(k, 6) << u * u * u, u * u * v, u * v * v, v * v * v;
    for (std::size_t g = 0; g < w.others.size(); ++g) {
      if (in.group[w.near[j]] == w.others[g]) M(k, base + static_cast<Eigen::Index>(g)) = 1.;
    }
  }
  return M;
}

// nullopt where the fit is rank-deficient or its gradient terms more than `inflation` times
// noisier than a full window's linear fit (4 / N in window units, unweighted).
std::optional<WindowFit> FitWindow(const Window& w, const StrainInput& in, int order,
                                   double inflation) {
  const Eigen::MatrixXd M = Design(w, in, order);
  if (M.rows() <= M.cols()) return std::nullopt;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  if (qr.rank() < M.cols()) return std::nullopt;
  const Eigen::MatrixXd cov = (M.transpose() * M).inverse();
  const double limit = inflation * 4. / static_cast<double>(M.rows());
  if (cov(1, 1) > limit || cov(2, 2) > limit) return std::nullopt;
  WindowFit f;
  f.C = qr.solve(w.Y);
  // Each component's covariance from the neighbours' mean variance.
  Eigen::Vector2d var = Eigen::Vector2d::Zero();
  if (!in.sigma.empty()) {
    for (std::size_t k : w.near)
      var += in.sigma[k].cwiseAbs2() / static_cast<double>(w.near.size());
  }
  f.cov_hoop = var.x() * cov;
  f.cov_axial = var.y() * cov;
  if (var.minCoeff() > 0.) {
    const Eigen::MatrixXd R = w.Y - M * f.C;
    const double dof = static_cast<double>(M.rows() - M.cols());
    const Eigen::Vector2d residual((R * w.hoop).squaredNorm(), (R * w.axis).squaredNorm());
    f.misfit = (residual / dof).cwiseQuotient(var).cwiseMax(1.);
  }
  return f;
}

// The window's displacements less their third-order part, taken from a cubic fit over the
// wider window `wide` (same point, same tangent plane): the strain window's quadratic fit then
// keeps its noise but loses the bias a third-order field (a bulge's flank) gives its gradient.
// Unchanged where the wide window is cut or its cubic fit ill-posed.
void RemoveThirdOrder(Window& w, const Window& wide, const StrainInput& in, double ratio) {
  const std::optional<WindowFit> cubic = FitWindow(wide, in, 3, 1e6);
  if (!cubic) return;
  for (std::size_t k = 0; k < w.near.size(); ++k) {
    const double u = w.uv[k].x() * ratio, v = w.uv[k].y() * ratio;  // in wide windows
    const Eigen::Vector4d t(u * u * u, u * u * v, u * v * v, v * v * v);
    w.Y.row(static_cast<Eigen::Index>(k)) -= t.transpose() * cubic->C.middleRows(6, 4);
  }
}

// The Green-Lagrange strain from a fit's gradient: F = dx/dS = the reference surface's
// tangents + the displacement's gradient.
void StrainFromFit(const WindowFit& f, const Window& w, const StrainInput& in,
                   const Eigen::Vector3d& a, const StrainOptions& o, PointStrain& out) {
  Eigen::Matrix<double, 3, 2> F;
  F.col(0) = w.hoop + f.C.row(1).transpose() / o.window_mm;
  F.col(1) = a + f.C.row(2).transpose() / o.window_mm;
  const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  out.e_hoop = E(0, 0);
  out.e_axial = E(1, 1);
  out.e_shear = E(0, 1);
  const double mean = 0.5 * (out.e_hoop + out.e_axial), half = 0.5 * (out.e_hoop - out.e_axial);
  const double radius = std::hypot(half, out.e_shear);
  out.e1 = mean + radius;
  out.e2 = mean - radius;
  out.angle_rad = 0.5 * std::atan2(2. * out.e_shear, out.e_hoop - out.e_axial);
  StrainSigmas(f.cov_hoop, f.cov_axial, o.window_mm, out);
  out.misfit_hoop = f.misfit.x();
  out.misfit_axial = f.misfit.y();
  out.ok = true;
}

PointStrain StrainAt(std::size_t i, const StrainInput& in, const Eigen::Vector3d& axis_point,
                     const Eigen::Vector3d& a, const StrainOptions& o, bool mix) {
  PointStrain out;
  std::optional<Window> w = GatherWindow(i, in, axis_point, a, o, mix, out);
  if (!w) return out;
  if (o.quadratic && o.cubic_window_mm > o.window_mm) {
    StrainOptions wide_options = o;
    wide_options.window_mm = o.cubic_window_mm;
    PointStrain unused;
    const std::optional<Window> wide =
        GatherWindow(i, in, axis_point, a, wide_options, mix, unused);
    if (wide) RemoveThirdOrder(*w, *wide, in, o.window_mm / o.cubic_window_mm);
  }
  const std::optional<WindowFit> fit = FitWindow(*w, in, o.quadratic ? 2 : 1, o.max_inflation);
  if (!fit) return out;
  StrainFromFit(*fit, *w, in, a, o, out);
  return out;
}

// The first well-posed fit of: every pair's points with the quadratic terms, then linear only
// (a lopsided window at the edge of the followed region, where the quadratic terms would
// amplify the noise), then the point's own pair's points the same two ways.
PointStrain FirstWellPosed(std::size_t i, const StrainInput& in, const Eigen::Vector3d& axis_point,
                           const Eigen::Vector3d& a, const StrainOptions& o) {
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

// The strain at the options' window; where its hoop or axial sigma exceeds `sigma_target`, at
// the window grown (the third-order window with it, up to `max_window_mm`) by the square root
// of the excess (a gradient's noise falls as the window's area at a fixed point density), kept
// only where both components agree with the window's within `grow_consistency` of its sigmas.
PointStrain StrainWithFallbacks(std::size_t i, const StrainInput& in,
                                const Eigen::Vector3d& axis_point, const Eigen::Vector3d& a,
                                const StrainOptions& o) {
  PointStrain s = FirstWellPosed(i, in, axis_point, a, o);
  s.window_mm = o.window_mm;
  if (!s.ok || o.sigma_target <= 0. || o.max_window_mm <= o.window_mm) return s;
  const double excess = std::max(s.sigma_e_hoop, s.sigma_e_axial) / o.sigma_target;
  if (excess <= 1.) return s;
  StrainOptions grown = o;
  grown.window_mm = std::min(o.max_window_mm, o.window_mm * std::sqrt(excess));
  grown.cubic_window_mm = o.cubic_window_mm * grown.window_mm / o.window_mm;
  PointStrain wide = FirstWellPosed(i, in, axis_point, a, grown);
  if (!wide.ok) return s;
  if (std::abs(wide.e_hoop - s.e_hoop) > o.grow_consistency * s.sigma_e_hoop ||
      std::abs(wide.e_axial - s.e_axial) > o.grow_consistency * s.sigma_e_axial)
    return s;
  wide.window_mm = grown.window_mm;
  return wide;
}

// The shift undoing the subsets' smoothing at point i (see SubsetSmoothingShifts).
Eigen::Vector3d SmoothingShift(std::size_t i, const StrainInput& in,
                               const Eigen::Vector3d& axis_point, const Eigen::Vector3d& a,
                               double window_mm, double subset_variance_px2) {
  StrainOptions o;
  o.window_mm = window_mm;
  o.min_points = 20;
  PointStrain unused;
  const std::optional<Window> w = GatherWindow(i, in, axis_point, a, o, false, unused);
  if (!w) return Eigen::Vector3d::Zero();
  // The left image's place about the point: px = c + J (hoop, axial) mm.
  const auto rows = static_cast<Eigen::Index>(w->near.size());
  Eigen::MatrixXd A(rows, 3), B(rows, 2);
  for (Eigen::Index k = 0; k < rows; ++k) {
    const std::size_t j = static_cast<std::size_t>(k);
    A.row(k) << 1., w->uv[j].x() * window_mm, w->uv[j].y() * window_mm;
    B.row(k) = in.px[w->near[j]].transpose();
  }
  const Eigen::Matrix2d J = A.colPivHouseholderQr().solve(B).bottomRows<2>().transpose();
  const Eigen::Matrix2d JtJ = J.transpose() * J;
  if (JtJ.determinant() < 1e-6) return Eigen::Vector3d::Zero();
  const Eigen::Matrix2d M = subset_variance_px2 * JtJ.inverse();  // footprint's moments, mm^2
  const std::optional<WindowFit> cubic = FitWindow(*w, in, 3, 1e6);
  if (!cubic) return Eigen::Vector3d::Zero();
  const double w2 = window_mm * window_mm;
  const Eigen::Vector3d hh = 2. * cubic->C.row(3).transpose() / w2;
  const Eigen::Vector3d ha = cubic->C.row(4).transpose() / w2;
  const Eigen::Vector3d aa = 2. * cubic->C.row(5).transpose() / w2;
  return -0.5 * (M(0, 0) * hh + 2. * M(0, 1) * ha + M(1, 1) * aa);
}

}  // namespace

std::vector<Eigen::Vector3d> SubsetSmoothingShifts(
    const std::vector<std::optional<Eigen::Vector3d>>& reference,
    const std::vector<std::optional<Eigen::Vector3d>>& current, const Eigen::Vector3d& axis_point,
    const Eigen::Vector3d& axis, const std::vector<Eigen::Vector2d>& left_px,
    double subset_variance_px2, double window_mm, const std::vector<int>& group) {
  std::vector<std::size_t> index;
  const StrainInput in = Followed(reference, current, {}, group, left_px, index);
  std::vector<Eigen::Vector3d> out(reference.size(), Eigen::Vector3d::Zero());
  if (in.px.empty() || window_mm <= 0.) return out;
  const Eigen::Vector3d a = axis.normalized();
  cv::parallel_for_(cv::Range(0, static_cast<int>(in.X.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      const auto i = static_cast<std::size_t>(k);
      out[index[i]] = SmoothingShift(i, in, axis_point, a, window_mm, subset_variance_px2);
    }
  });
  return out;
}

void StrainOptions::Check() const {
  options::ExpectPositive("window_mm", window_mm);
  options::ExpectInRange("min_points", min_points, 8, 100000);
  options::ExpectInRange("max_offcentre", max_offcentre, 0., 1.);
  options::ExpectInRange("max_inflation", max_inflation, 1., 1000.);
  options::ExpectInRange("cubic_window_mm", cubic_window_mm, 0., 1e4);
  options::ExpectInRange("sigma_target", sigma_target, 0., 1.);
  options::ExpectInRange("max_window_mm", max_window_mm, 0., 1e4);
  options::ExpectInRange("grow_consistency", grow_consistency, 0., 100.);
}

std::vector<PointStrain> SurfaceStrains(
    const std::vector<std::optional<Eigen::Vector3d>>& reference,
    const std::vector<std::optional<Eigen::Vector3d>>& current, const Eigen::Vector3d& axis_point,
    const Eigen::Vector3d& axis, const StrainOptions& o,
    const std::vector<Eigen::Vector2d>& sigma_mm, const std::vector<int>& group) {
  o.Check();
  std::vector<std::size_t> index;
  const StrainInput in = Followed(reference, current, sigma_mm, group, {}, index);
  std::vector<PointStrain> out(reference.size());
  const Eigen::Vector3d a = axis.normalized();
  cv::parallel_for_(cv::Range(0, static_cast<int>(in.X.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      const auto i = static_cast<std::size_t>(k);
      out[index[i]] = StrainWithFallbacks(i, in, axis_point, a, o);
      if (o.widen_by_misfit && out[index[i]].ok) WidenByMisfit(out[index[i]]);
    }
  });
  return out;
}

}  // namespace tubescope
