#include "analysis/fit/cylinder_fit.h"

#include "analysis/fit/circle_fit.h"
#include "analysis/fit/robust_rows.h"
#include "analysis/fit/sigma_weights.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <utility>

namespace tubescope {
namespace {

// Converged, or out of iterations with the cost no longer moving: the last 10 iterations took
// less than 1e-6 of it off (a Huber loss over thousands of points can creep on).
bool Settled(const ceres::Solver::Summary& s) {
  if (s.termination_type == ceres::CONVERGENCE) return true;
  if (s.termination_type != ceres::NO_CONVERGENCE || s.iterations.size() < 10) return false;
  const double before = s.iterations[s.iterations.size() - 10].cost;
  return before - s.final_cost <= 1e-6 * std::abs(s.final_cost);
}

// Residuals of the points: distance from the axis through p0 = c + a u + b v with direction s
// (unit, on the sphere manifold), minus R. u, v are a fixed basis perpendicular to the start
// axis (removes the gauge freedom of p0 along the axis). One block for all points, each with
// its own Huber loss (robust_rows.h), analytic derivatives: with n the unit direction of
// (x - p0) x s, de/ds = n x (x - p0), de/da = n . (s x u), de/db = n . (s x v), de/dR = -1.
// With weights (one per point, or empty), each residual is w e (sigma_weights.h).
class AxisDistances : public ceres::CostFunction {
 public:
  AxisDistances(std::vector<const Eigen::Vector3d*> points, std::vector<double> weights,
                const Eigen::Vector3d& c, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                double huber_mm)
      : points_(std::move(points)),
        weights_(std::move(weights)),
        c_(c),
        u_(u),
        v_(v),
        huber_(huber_mm) {
    set_num_residuals(static_cast<int>(points_.size()));
    *mutable_parameter_block_sizes() = {3, 2, 1};
  }

  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    const Eigen::Vector3d s(p[0][0], p[0][1], p[0][2]);
    const Eigen::Vector3d p0 = c_ + p[1][0] * u_ + p[1][1] * v_;
    const Eigen::Vector3d su = s.cross(u_), sv = s.cross(v_);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector3d d = *points_[i] - p0;
      const Eigen::Vector3d cross = d.cross(s);
      const double norm = std::sqrt(cross.squaredNorm() + 1e-18);
      const double w = weights_.empty() ? 1. : weights_[i];
      r[i] = w * (norm - p[2][0]);
      const double scale = w * HuberRow(huber_, &r[i]);
      if (!jac) continue;
      const Eigen::Vector3d n = cross / norm;
      if (jac[0]) Eigen::Map<Eigen::Vector3d>(jac[0] + 3 * i) = scale * n.cross(d);
      if (jac[1]) jac[1][2 * i] = scale * n.dot(su), jac[1][2 * i + 1] = scale * n.dot(sv);
      if (jac[2]) jac[2][i] = -scale;
    }
    return true;
  }

 private:
  std::vector<const Eigen::Vector3d*> points_;
  std::vector<double> weights_;
  Eigen::Vector3d c_, u_, v_;
  double huber_;
};

}  // namespace

void CylinderFitOptions::Check() const {
  options::ExpectNonNegative("huber_mm", huber_mm);
  options::ExpectInRange("max_iterations", max_iterations, 1, 100000);
  options::Expect(max_points >= 10, "max_points", max_points, "a number >= 10");
  options::ExpectInRange("trim_rounds", trim_rounds, 0, 100);
  options::ExpectPositive("trim_sigma", trim_sigma);
  options::ExpectNonNegative("trim_floor_mm", trim_floor_mm);
}

namespace {

// Where the iterations start: the axis and a basis (u, v) perpendicular to it, the axis point's
// offset (a, b) from the centroid c in that basis, the radius; from the prior's start, else from
// PCA of the points and a circle fit (Kasa) of them in the (u, v) plane.
struct CylinderSeed {
  Eigen::Vector3d c, axis, u, v;
  double ab[2] = {0., 0.};
  double radius = 0.;
};

CylinderSeed SeedOf(const std::vector<Eigen::Vector3d>& pts, const CylinderPrior& prior) {
  CylinderSeed seed;
  seed.c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) seed.c += p;
  seed.c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - seed.c) * (p - seed.c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  seed.axis = eig.eigenvectors().col(2);
  seed.u = eig.eigenvectors().col(1), seed.v = eig.eigenvectors().col(0);
  if (prior.start) {
    seed.axis = prior.start->axis.normalized();
    seed.u = seed.axis.unitOrthogonal();
    seed.v = seed.axis.cross(seed.u);
    seed.ab[0] = (prior.start->point - seed.c).dot(seed.u);
    seed.ab[1] = (prior.start->point - seed.c).dot(seed.v);
    seed.radius = prior.start->radius_mm;
  } else {
    KasaCircle kasa;
    for (const auto& p : pts) kasa.Add({(p - seed.c).dot(seed.u), (p - seed.c).dot(seed.v)});
    const Eigen::Vector3d circle = kasa.Solve();
    seed.ab[0] = circle[0];
    seed.ab[1] = circle[1];
    seed.radius = circle[2];
  }
  return seed;
}

// The points of `pts` within max(trim_sigma * 1.4826 * MAD, trim_floor_mm) of the cylinder
// (axis through p0 along dir), with their weights.
void KeepNearSurface(const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& weights,
                     const Eigen::Vector3d& p0, const Eigen::Vector3d& dir, double radius,
                     const CylinderFitOptions& o, std::vector<const Eigen::Vector3d*>& used,
                     std::vector<double>& used_weights) {
  std::vector<double> res(pts.size()), absdev;
  for (std::size_t i = 0; i < pts.size(); ++i) res[i] = (pts[i] - p0).cross(dir).norm() - radius;
  for (double r : res) absdev.push_back(std::abs(r));
  std::nth_element(absdev.begin(), absdev.begin() + absdev.size() / 2, absdev.end());
  const double limit = std::max(o.trim_sigma * 1.4826 * absdev[absdev.size() / 2], o.trim_floor_mm);
  used.clear();
  used_weights.clear();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (std::abs(res[i]) > limit) continue;
    used.push_back(&pts[i]);
    if (!weights.empty()) used_weights.push_back(weights[i]);
  }
}

}  // namespace

CylinderFit FitCylinder(const std::vector<Eigen::Vector3f>& all, const CylinderFitOptions& o,
                        std::span<const float> sigma, const CylinderPrior& prior) {
  CylinderFit fit;
  if (all.size() < 10) {
    fit.message = "too few points for a cylinder fit (" + std::to_string(all.size()) + ")";
    return fit;
  }
  const std::size_t step = std::max<std::size_t>(1, all.size() / o.max_points);
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < all.size(); i += step) pts.push_back(all[i].cast<double>());
  std::vector<double> weights;  // of pts (empty: unweighted)
  if (!sigma.empty() && sigma.size() == all.size()) {
    const std::vector<double> w = SigmaWeights(sigma);
    for (std::size_t i = 0; i < w.size(); i += step) weights.push_back(w[i]);
  }
  fit.points_used = pts.size();
  CylinderSeed seed = SeedOf(pts, prior);
  const Eigen::Vector3d &c = seed.c, &u = seed.u, &v = seed.v;
  double* ab = seed.ab;
  double& radius = seed.radius;
  double s[3] = {seed.axis.x(), seed.axis.y(), seed.axis.z()};
  ceres::Solver::Summary summary;
  std::vector<const Eigen::Vector3d*> used;
  std::vector<double> used_weights = weights;
  for (const auto& p : pts) used.push_back(&p);
  for (int round = 0; round <= o.trim_rounds; ++round) {
    ceres::Problem problem;
    problem.AddResidualBlock(new AxisDistances(used, used_weights, c, u, v, o.huber_mm), nullptr, s,
                             ab, &radius);
    problem.SetManifold(s, new ceres::SphereManifold<3>());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = o.max_iterations;
    so.num_threads = 1;  // one block; the corrected and uncorrected fits run side by side
    so.function_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    ceres::Solve(so, &problem, &summary);
    fit.iterations += static_cast<int>(summary.iterations.size());
    fit.points_used = used.size();
    if (round == o.trim_rounds) break;
    // Trim: robust spread of the residuals over all sampled points.
    const Eigen::Vector3d dir = Eigen::Vector3d(s[0], s[1], s[2]).normalized();
    KeepNearSurface(pts, weights, c + ab[0] * u + ab[1] * v, dir, radius, o, used, used_weights);
    if (used.size() < 10) break;
  }
  fit.ok = summary.IsSolutionUsable() && Settled(summary);
  fit.message = summary.BriefReport();
  fit.axis = Eigen::Vector3d(s[0], s[1], s[2]).normalized();
  if (prior.prefer_direction.squaredNorm() > 0. && fit.axis.dot(prior.prefer_direction) < 0.)
    fit.axis = -fit.axis;
  const Eigen::Vector3d p0 = c + ab[0] * u + ab[1] * v;
  // Point on the axis nearest the centroid.
  fit.point = p0 + (c - p0).dot(fit.axis) * fit.axis;
  fit.radius_mm = radius;
  double sum2 = 0.;
  for (const Eigen::Vector3d* p : used) {
    const double e = (*p - fit.point).cross(fit.axis).norm() - radius;
    sum2 += e * e;
  }
  fit.rms_mm = std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, used.size())));
  return fit;
}

}  // namespace tubescope
