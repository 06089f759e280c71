#include "analysis/fit/circle_fit.h"

#include <ceres/ceres.h>

#include <Eigen/LU>
#include <limits>

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

namespace tubescope {
namespace {

struct CircleResidual {
  CircleResidual(double x, double y, double w) : x_(x), y_(y), w_(w) {}
  template <typename T>
  bool operator()(const T* c, T* r) const {
    const T dx = T(x_) - c[0], dy = T(y_) - c[1];
    r[0] = T(w_) * (sqrt(dx * dx + dy * dy + T(1e-18)) - c[2]);
    return true;
  }
  double x_, y_, w_;  // w_: the point's fit weight
};

}  // namespace

void CircleFitOptions::Check() const {
  options::ExpectNonNegative("huber_mm", huber_mm);
  options::ExpectInRange("trim_rounds", trim_rounds, 0, 100);
  options::ExpectPositive("trim_sigma", trim_sigma);
  options::ExpectNonNegative("trim_floor_mm", trim_floor_mm);
  options::Expect(min_points >= 3, "min_points", min_points, "a number >= 3");
}

Eigen::Vector3d KasaCircle::Solve(double min_radius_squared) const {
  const Eigen::Vector3d sol = a_.ldlt().solve(b_);
  const double x = 0.5 * sol[0], y = 0.5 * sol[1];
  return {x, y, std::sqrt(std::max(min_radius_squared, sol[2] + x * x + y * y))};
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points, const CircleFitOptions& o,
                    std::span<const double> weights) {
  if (weights.size() != points.size()) weights = {};
  auto weight = [&](std::size_t i) { return weights.empty() ? 1. : weights[i]; };
  CircleFit out;
  if (points.size() < std::max<std::size_t>(3, o.min_points)) {
    out.message = fmt::format("{} points, at least {} needed", points.size(),
                              std::max<std::size_t>(3, o.min_points));
    return out;
  }
  KasaCircle kasa;
  for (const Eigen::Vector2d& p : points) kasa.Add(p);
  const Eigen::Vector3d start = kasa.Solve();
  double c[3] = {start[0], start[1], start[2]};
  auto distance = [&](const Eigen::Vector2d& p) {
    return std::hypot(p.x() - c[0], p.y() - c[1]) - c[2];
  };
  double limit = 1e30;
  ceres::Solver::Summary summary;
  for (int round = 0; round <= std::max(0, o.trim_rounds); ++round) {
    ceres::Problem problem;
    std::size_t used = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d& p = points[i];
      if (std::abs(distance(p)) > limit) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CircleResidual, 1, 3>(
                                   new CircleResidual(p.x(), p.y(), weight(i))),
                               o.huber_mm > 0. ? new ceres::HuberLoss(o.huber_mm) : nullptr, c);
      ++used;
    }
    if (used < std::max<std::size_t>(3, o.min_points)) break;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 50;
    ceres::Solve(so, &problem, &summary);
    out.points_used = used;
    std::vector<double> dev;
    dev.reserve(points.size());
    double sq = 0., weighted_sq = 0.;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();  // J^T W J of (centre, radius)
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d& p = points[i];
      const double d = distance(p), w2 = weight(i) * weight(i);
      if (std::abs(d) <= limit) {
        sq += d * d;
        weighted_sq += w2 * d * d;
        const Eigen::Vector2d n = (p - Eigen::Vector2d(c[0], c[1])).normalized();
        const Eigen::Vector3d row(n.x(), n.y(), 1.);
        normal += w2 * row * row.transpose();
      }
      dev.push_back(std::abs(d));
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
    // Weighted: the radius' variance is s0^2 [(J^T W J)^-1]_RR, with s0^2 = sum w^2 d^2 / n
    // the unit weight's; scaled so that rms_mm^2 times the factor still gives it.
    out.radius_variance_factor = lu.isInvertible()
                                     ? lu.inverse()(2, 2) * (sq > 0. ? weighted_sq / sq : 1.)
                                     : std::numeric_limits<double>::infinity();
    out.rms_mm = std::sqrt(sq / static_cast<double>(used));
    std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end());
    limit = std::max(o.trim_sigma * 1.4826 * dev[dev.size() / 2], o.trim_floor_mm);
  }
  out.ok = summary.IsSolutionUsable() && std::isfinite(c[2]) && c[2] > 0.;
  out.message = summary.BriefReport();
  out.centre = {c[0], c[1]};
  out.radius_mm = c[2];
  return out;
}

}  // namespace tubescope
