#include "analysis/pipeline/internal/crossing_window.h"

#include <Eigen/Cholesky>

#include <cmath>

#include <fmt/core.h>

namespace tubescope::internal {
namespace {

constexpr double kMaxWidening = 8.;

// The window of `shape` as it is: its points, their scatter about the model and the model
// value's variance factor at the crossing (0 where the points cannot pin the model).
Window FitWindow(const std::vector<Eigen::Vector3f>& pts,
                 const std::vector<const std::string*>& pair_of, double h, int side,
                 const WindowShape& shape) {
  Window w;
  const int terms = shape.Terms();
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  double rr = 0.;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3f& q = pts[i];
    if (!InCrossingWindow(q, h, side, shape)) continue;
    const double r = std::hypot(q.x(), q.z()), dh = q.y() - h;
    Eigen::Vector4d row(1., std::atan2(q.z(), side * q.x()) * shape.radius, dh,
                        shape.quadratic ? dh * dh : 0.);
    normal += row * row.transpose(), rhs += row * r, rr += r * r;
    ++w.n;
    w.fraction[*pair_of[i]] += 1.;
  }
  for (auto& [id, f] : w.fraction) f /= static_cast<double>(w.n);
  if (w.n <= static_cast<std::size_t>(terms)) return w;
  const auto N = normal.topLeftCorner(terms, terms);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt{Eigen::MatrixXd(N)};
  const Eigen::VectorXd beta = ldlt.solve(rhs.head(terms));
  w.scatter_variance =
      std::max(0., (rr - beta.dot(rhs.head(terms))) / static_cast<double>(w.n - terms));
  const Eigen::VectorXd e0 = Eigen::VectorXd::Unit(terms, 0);
  w.factor = ldlt.solve(e0)[0];
  if (!std::isfinite(w.factor) || w.factor <= 0.) w.factor = 1. / static_cast<double>(w.n);
  return w;
}

std::string SideFlag(const Window& w, int side, const WindowShape& shape) {
  if (w.widened == 1. && w.factor > 0.) return "";
  const std::string where = fmt::format("{}X laser-line crossing: {} points within ±{:.1f} mm "
                                        "(needs {})",
                                        side > 0 ? "+" : "-", w.own_points, shape.half_arc,
                                        shape.MinPoints());
  if (w.factor <= 0.) return where + ", its sigma part not estimated";
  return where + fmt::format(", sigma from ±{:.0f} mm", w.widened * shape.half_arc);
}

}  // namespace

bool InCrossingWindow(const Eigen::Vector3f& q, double h, int side, const WindowShape& s) {
  if (std::abs(q.y() - h) > s.half_h || side * q.x() <= 0.f) return false;
  return std::abs(std::atan2(q.z(), side * q.x())) * s.radius <= s.half_arc;
}

Window CrossingWindow(const std::vector<Eigen::Vector3f>& pts,
                      const std::vector<const std::string*>& pair_of, double h, int side,
                      const WindowShape& shape) {
  Window w = FitWindow(pts, pair_of, h, side, shape);
  const std::size_t own = w.n;
  WindowShape wide = shape;
  for (double k = 2.; w.n < shape.MinPoints() && k <= kMaxWidening; k *= 2.) {
    wide.half_arc = k * shape.half_arc;
    w = FitWindow(pts, pair_of, h, side, wide);
    w.widened = k;
  }
  w.own_points = own;
  return w;
}

std::string CrossingFlag(const Window& plus_x, const Window& minus_x, const WindowShape& shape) {
  const std::string a = SideFlag(plus_x, 1, shape), b = SideFlag(minus_x, -1, shape);
  if (a.empty() || b.empty()) return a + b;
  return a + "; " + b;
}

}  // namespace tubescope::internal
