#include "analysis/stagger_correction.h"

#include <ceres/ceres.h>

#include <cmath>

#include <fmt/core.h>

namespace tubescope {
namespace {

// Distance of a slice point (2D, horizontal plane) from its slice's section, minus the
// section's radius at that angle; pair B's points are moved by the shared shift first. The
// section is a circle (centre circle[0..1], radius circle[2]) plus, when `oval`, the second
// harmonic circle[3] cos 2t + circle[4] sin 2t: a loaded tube ovalizes, and fitting an oval
// section with a circle biases the shift because each pair sees a different part of it.
struct SliceResidual {
  SliceResidual(double x, double z, bool moved, bool oval)
      : x_(x), z_(z), moved_(moved), oval_(oval) {}
  template <typename T>
  bool operator()(const T* circle, const T* oval, const T* shift, T* r) const {
    T x = T(x_), z = T(z_);
    if (moved_) {
      x += shift[0];
      z += shift[1];
    }
    const T dx = x - circle[0], dz = z - circle[1];
    const T rho2 = dx * dx + dz * dz + T(1e-18);
    T radius = circle[2];
    if (oval_) {
      // cos 2t = (dx^2 - dz^2) / rho^2, sin 2t = 2 dx dz / rho^2.
      radius += (oval[0] * (dx * dx - dz * dz) + oval[1] * T(2.) * dx * dz) / rho2;
    }
    r[0] = sqrt(rho2) - radius;
    return true;
  }
  double x_, z_;
  bool moved_, oval_;
};

}  // namespace

void StaggerOptions::Check() const {
  options::Expect(std::isfinite(from_height_mm), "from_height_mm", from_height_mm, "a number");
  options::Expect(to_height_mm > from_height_mm && std::isfinite(to_height_mm), "to_height_mm",
                  to_height_mm, fmt::format("a number above from_height_mm ({})", from_height_mm));
  options::ExpectInRange("slices", slices, 1, 1000);
  options::ExpectPositive("thickness_mm", thickness_mm);
  options::ExpectNonNegative("huber_mm", huber_mm);
  options::Expect(max_arc_angle_deg > 0. && max_arc_angle_deg <= 180., "max_arc_angle_deg",
                  max_arc_angle_deg, "an angle in (0, 180] degrees");
  options::ExpectInRange("min_points_per_pair", min_points_per_pair, 3, 100000000);
}

StaggerResult EstimateStagger(const std::vector<Eigen::Vector3f>& pair_a,
                              const std::vector<Eigen::Vector3f>& pair_b,
                              const Eigen::Vector3d& base, const Eigen::Vector3d& up_in,
                              const StaggerOptions& o) {
  StaggerResult out;
  const Eigen::Vector3d up = up_in.normalized();
  const Eigen::Vector3d ex =
      (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(up) * up).normalized();
  const Eigen::Vector3d ez = ex.cross(up);
  const int n = std::max(1, o.slices);
  struct Slice {
    double h;
    std::vector<Eigen::Vector2d> a, b;
    double circle[3];
  };
  double oval[2] = {0., 0.};  // shared by all slices
  std::vector<Slice> slices(n);
  for (int i = 0; i < n; ++i) {
    slices[i].h = n == 1 ? o.from_height_mm
                         : o.from_height_mm + (o.to_height_mm - o.from_height_mm) * i / (n - 1);
  }
  auto bin = [&](const std::vector<Eigen::Vector3f>& pts, bool is_b) {
    for (const Eigen::Vector3f& pf : pts) {
      const Eigen::Vector3d d = pf.cast<double>() - base;
      const double h = d.dot(up);
      for (Slice& s : slices) {
        if (std::abs(h - s.h) <= 0.5 * o.thickness_mm) {
          (is_b ? s.b : s.a).emplace_back(d.dot(ex), d.dot(ez));
        }
      }
    }
  };
  bin(pair_a, false);
  bin(pair_b, true);

  double shift[2] = {0., 0.};
  // Start circles: algebraic (Kasa) fit of both arcs of a slice together.
  for (Slice& s : slices) {
    if (static_cast<int>(s.a.size()) < o.min_points_per_pair ||
        static_cast<int>(s.b.size()) < o.min_points_per_pair) {
      s.a.clear();
      continue;
    }
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const auto* set : {&s.a, &s.b}) {
      for (const Eigen::Vector2d& p : *set) {
        const Eigen::Vector3d row(p.x(), p.y(), 1.);
        A += row * row.transpose();
        b += row * p.squaredNorm();
      }
    }
    const Eigen::Vector3d sol = A.ldlt().solve(b);
    s.circle[0] = 0.5 * sol[0];
    s.circle[1] = 0.5 * sol[1];
    s.circle[2] =
        std::sqrt(std::max(1., sol[2] + s.circle[0] * s.circle[0] + s.circle[1] * s.circle[1]));
    // Keep the middle of each arc (facing its pair).
    const double max_angle = o.max_arc_angle_deg * M_PI / 180.;
    for (auto* set : {&s.a, &s.b}) {
      Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& p : *set) {
        mean_dir += (p - Eigen::Vector2d(s.circle[0], s.circle[1])).normalized();
      }
      const double mid = std::atan2(mean_dir.y(), mean_dir.x());
      std::erase_if(*set, [&](const Eigen::Vector2d& p) {
        const double a = std::atan2(p.y() - s.circle[1], p.x() - s.circle[0]);
        return std::abs(std::remainder(a - mid, 2. * M_PI)) > max_angle;
      });
    }
    ++out.slices_used;
  }
  if (out.slices_used == 0) {
    out.message = fmt::format("no slice between {:g} and {:g} mm has {} points from both pairs",
                              o.from_height_mm, o.to_height_mm, o.min_points_per_pair);
    return out;
  }
  auto residual = [&](const Slice& s, const Eigen::Vector2d& p, bool moved) {
    double r = 0.;
    SliceResidual(p.x(), p.y(), moved, o.ovalization)(s.circle, oval, shift, &r);
    return r;
  };
  // Rounds: fit, then leave out points far from their circle (stereo streaks at the
  // silhouettes sit on one side of each pair's arc and would bias the shift), fit again.
  double limit = 1e30;
  ceres::Solver::Summary summary;
  struct Used {
    const Slice* slice;
    const Eigen::Vector2d* point;
    bool moved;
  };
  std::vector<Used> used;  // the points of the round's fit
  // Round 0 fits circles only (the ovalization held at 0): from a zero start the shift and
  // the oval term can trade for each other when the shift is large (a 6 mm shift converged
  // to 0.5 mm once); the later rounds free the oval term from that circle solution.
  for (int round = 0; round < (o.ovalization ? 4 : 3); ++round) {
    ceres::Problem problem;
    used.clear();
    for (Slice& s : slices) {
      if (s.a.empty()) continue;
      for (int k = 0; k < 2; ++k) {
        const auto& set = k == 0 ? s.a : s.b;
        const std::size_t step = std::max<std::size_t>(1, set.size() / 3000);
        for (std::size_t i = 0; i < set.size(); i += step) {
          if (std::abs(residual(s, set[i], k == 1)) > limit) continue;
          used.push_back({&s, &set[i], k == 1});
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<SliceResidual, 1, 3, 2, 2>(
                  new SliceResidual(set[i].x(), set[i].y(), k == 1, o.ovalization)),
              new ceres::HuberLoss(o.huber_mm), s.circle, oval, shift);
        }
      }
    }
    if ((!o.ovalization || round == 0) && problem.HasParameterBlock(oval)) {
      problem.SetParameterBlockConstant(oval);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_SCHUR;
    so.max_num_iterations = 100;
    so.num_threads = 2;
    ceres::Solve(so, &problem, &summary);
    std::vector<double> dev;
    for (const Slice& s : slices) {
      if (s.a.empty()) continue;
      for (int k = 0; k < 2; ++k) {
        for (const auto& p : k == 0 ? s.a : s.b) dev.push_back(std::abs(residual(s, p, k == 1)));
      }
    }
    std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end());
    limit = std::max(3. * 1.4826 * dev[dev.size() / 2], 0.5);
  }
  out.ok = summary.IsSolutionUsable();
  out.message = summary.BriefReport();
  out.shift = shift[0] * ex + shift[1] * ez;
  double sum2 = 0.;
  for (const Used& u : used) sum2 += std::pow(residual(*u.slice, *u.point, u.moved), 2);
  out.rms_mm = std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, used.size())));
  out.huber_cost_mm = std::sqrt(2. * summary.final_cost / std::max(1, summary.num_residuals));
  return out;
}

}  // namespace tubescope
