#include "analysis/stagger/stagger_correction.h"

#include "analysis/fit/circle_fit.h"
#include "analysis/fit/robust_rows.h"
#include "analysis/fit/sigma_weights.h"

#include <ceres/ceres.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>
#include <utility>

#include <fmt/core.h>

namespace tubescope {
namespace {

// Distance of a slice point (2D, horizontal plane) from its slice's section, minus the
// section's radius at that angle; pair B's points are moved by the shared shift first. The
// section is a circle (centre circle[0..1], radius circle[2]) plus, when `oval`, the second
// harmonic oval[0] cos 2t + oval[1] sin 2t: a loaded tube ovalizes, and fitting an oval
// section with a circle biases the shift because each pair sees a different part of it.
// `d` (when given) receives the partial derivatives: circle (3), oval (2), shift (2).
double SectionResidual(double x, double z, bool moved, bool oval_on, const double* circle,
                       const double* oval, const double* shift, double* d = nullptr) {
  const double m = moved ? 1. : 0.;
  const double dx = x + m * shift[0] - circle[0], dz = z + m * shift[1] - circle[1];
  const double rho2 = dx * dx + dz * dz + 1e-18, rho = std::sqrt(rho2);
  // cos 2t = (dx^2 - dz^2) / rho^2, sin 2t = 2 dx dz / rho^2.
  const double c2 = (dx * dx - dz * dz) / rho2, s2 = 2. * dx * dz / rho2;
  const double o0 = oval_on ? oval[0] : 0., o1 = oval_on ? oval[1] : 0.;
  if (d) {
    // The oval term is N / rho^2 with N = o0 (dx^2 - dz^2) + 2 o1 dx dz.
    const double n = o0 * (dx * dx - dz * dz) + 2. * o1 * dx * dz;
    const double df_dx = (2. * (o0 * dx + o1 * dz) * rho2 - 2. * n * dx) / (rho2 * rho2);
    const double df_dz = (2. * (o1 * dx - o0 * dz) * rho2 - 2. * n * dz) / (rho2 * rho2);
    const double dr_dx = dx / rho - df_dx, dr_dz = dz / rho - df_dz;
    const double row[7] = {-dr_dx,    -dr_dz,   -1., oval_on ? -c2 : 0., oval_on ? -s2 : 0.,
                           m * dr_dx, m * dr_dz};
    std::copy(row, row + 7, d);
  }
  return rho - circle[2] - (o0 * c2 + o1 * s2);
}

// One pair's points of one slice as one residual block (parameters: circle, oval, shift),
// each point with its own Huber loss (robust_rows.h): a block per point made Ceres's
// bookkeeping the costliest stage after stereo (0.26 s a frame).
class ArcCost : public ceres::CostFunction {
 public:
  ArcCost(std::vector<Eigen::Vector2d> points, std::vector<double> weights, bool moved, bool oval,
          double huber_mm)
      : points_(std::move(points)),
        weights_(std::move(weights)),
        moved_(moved),
        oval_(oval),
        huber_(huber_mm) {
    set_num_residuals(static_cast<int>(points_.size()));
    *mutable_parameter_block_sizes() = {3, 2, 2};
  }

  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    double d[7];
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const double e = SectionResidual(points_[i].x(), points_[i].y(), moved_, oval_, p[0], p[1],
                                       p[2], jac ? d : nullptr);
      const double w = weights_.empty() ? 1. : weights_[i];
      r[i] = w * e;
      const double scale = w * HuberRow(huber_, &r[i]);
      if (!jac) continue;
      const int offset[3] = {0, 3, 5}, size[3] = {3, 2, 2};
      for (int b = 0; b < 3; ++b) {
        if (!jac[b]) continue;
        for (int j = 0; j < size[b]; ++j) jac[b][i * size[b] + j] = scale * d[offset[b] + j];
      }
    }
    return true;
  }

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> weights_;  // empty: 1
  bool moved_, oval_;
  double huber_;
};

// Each point's weight, median sigma / sigma over both pairs' points; empty without sigmas.
std::pair<std::vector<double>, std::vector<double>> Weights(const StaggerSigmas& sigmas,
                                                            std::size_t na, std::size_t nb) {
  if (sigmas.a.empty() || sigmas.b.empty() || sigmas.a.size() != na || sigmas.b.size() != nb) {
    return {};
  }
  std::vector<float> all(sigmas.a.begin(), sigmas.a.end());
  all.insert(all.end(), sigmas.b.begin(), sigmas.b.end());
  const double median = MedianSigma(all);
  if (!(median > 0.)) return {};
  return {SigmaWeights(sigmas.a, median), SigmaWeights(sigmas.b, median)};
}

// Kasa circle through the points of `sets`, the second set moved by `offset_second`.
Eigen::Vector3d KasaOf(std::initializer_list<const std::vector<Eigen::Vector2d>*> sets,
                       const Eigen::Vector2d& offset_second) {
  KasaCircle kasa;
  int index = 0;
  for (const auto* set : sets) {
    const Eigen::Vector2d offset = index++ == 1 ? offset_second : Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : *set) kasa.Add(p + offset);
  }
  return kasa.Solve(1.);
}

double MedianOf(std::vector<Eigen::Vector2d> v, int coordinate) {
  std::vector<double> x;
  for (const Eigen::Vector2d& p : v) x.push_back(p[coordinate]);
  std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
  return x[x.size() / 2];
}

// The covariance of the shift from the last fit: the cluster-robust ("sandwich")
// estimate B M B, B = (J^T J)^-1, M = G / (G - 1) sum_c g_c g_c^T with g_c = J_c^T r_c over each
// cluster c of G (`cluster_of`: one pair's arcs of covariance_cluster_slices neighbouring
// slices). A stereo cloud's errors are correlated along the surface (subsets overlap, a
// slice's shape deviation is shared by its points, and the tiled slices touch): taking the
// residuals as independent gave a sigma half the shift's real error; independent clusters
// allow any correlation inside one. Zero where the problem is singular.
Eigen::Matrix2d ShiftCovariance(ceres::Problem& problem, double* shift,
                                const std::map<ceres::ResidualBlockId, int>& cluster_of) {
  std::vector<double*> blocks, all;
  problem.GetParameterBlocks(&all);
  std::map<const double*, int> offset;
  int n = 0;
  for (double* b : all) {
    if (problem.IsParameterBlockConstant(b)) continue;
    blocks.push_back(b);
    offset[b] = n;
    n += problem.ParameterBlockSize(b);
  }
  std::vector<ceres::ResidualBlockId> arcs;
  problem.GetResidualBlocks(&arcs);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.residual_blocks = arcs;
  std::vector<double> r;
  ceres::CRSMatrix J;
  problem.Evaluate(eo, nullptr, &r, nullptr, &J);
  Eigen::MatrixXd bread = Eigen::MatrixXd::Zero(n, n), meat = Eigen::MatrixXd::Zero(n, n);
  std::map<int, Eigen::VectorXd> g;  // per cluster
  int row = 0;
  for (ceres::ResidualBlockId arc : arcs) {
    Eigen::VectorXd& gc = g.try_emplace(cluster_of.at(arc), Eigen::VectorXd::Zero(n)).first->second;
    const int rows = problem.GetCostFunctionForResidualBlock(arc)->num_residuals();
    for (int end = row + rows; row < end; ++row) {
      for (int a = J.rows[row]; a < J.rows[row + 1]; ++a) {
        gc[J.cols[a]] += J.values[a] * r[row];
        for (int b = J.rows[row]; b < J.rows[row + 1]; ++b)
          bread(J.cols[a], J.cols[b]) += J.values[a] * J.values[b];
      }
    }
  }
  for (const auto& [id, gc] : g) meat += gc * gc.transpose();
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  const int clusters = static_cast<int>(g.size());
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(bread);
  if (clusters < 2 || !lu.isInvertible()) return c;
  const Eigen::MatrixXd B = lu.inverse();
  const int k = offset.at(shift);
  const Eigen::MatrixXd Bs = B.middleRows(k, 2);
  c = Bs * meat * Bs.transpose() * (clusters / (clusters - 1.));
  return c;
}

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
  options::ExpectInRange("max_points_per_pair", max_points_per_pair, 3, 100000000);
  options::ExpectInRange("covariance_cluster_slices", covariance_cluster_slices, 1, 100000);
}

HorizontalBasis HorizontalBasisOf(const Eigen::Vector3d& up_in) {
  const Eigen::Vector3d up = up_in.normalized();
  HorizontalBasis b;
  b.ex = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(up) * up).normalized();
  b.ez = b.ex.cross(up);
  return b;
}

namespace {

// One slice of the band: its height, each pair's points in the horizontal basis with their
// weights (empty: unweighted), and its section circle (centre x, z and radius).
struct Slice {
  double h;
  std::vector<Eigen::Vector2d> a, b;
  std::vector<double> wa, wb;
  double circle[3];
};

// The slices between the options' heights, each pair's points binned into those whose slab
// holds them (the centres are evenly spaced: a point can only be in the few around its height).
std::vector<Slice> BinSlices(const std::vector<Eigen::Vector3f>& pair_a,
                             const std::vector<Eigen::Vector3f>& pair_b,
                             const Eigen::Vector3d& base, const Eigen::Vector3d& up,
                             const HorizontalBasis& basis, const StaggerOptions& o,
                             const std::vector<double>& weight_a,
                             const std::vector<double>& weight_b) {
  const int n = std::max(1, o.slices);
  const bool weighted = !weight_a.empty();
  std::vector<Slice> slices(n);
  for (int i = 0; i < n; ++i) {
    slices[i].h = n == 1 ? o.from_height_mm
                         : o.from_height_mm + (o.to_height_mm - o.from_height_mm) * i / (n - 1);
  }
  const double spacing = n == 1 ? 1. : (o.to_height_mm - o.from_height_mm) / (n - 1);
  const int reach = static_cast<int>(std::ceil(0.5 * o.thickness_mm / spacing));
  auto bin = [&](const std::vector<Eigen::Vector3f>& pts, bool is_b) {
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const Eigen::Vector3d d = pts[k].cast<double>() - base;
      const double h = d.dot(up);
      const double nearest = std::round((h - o.from_height_mm) / spacing);
      if (nearest < -reach || nearest > n - 1 + reach) continue;
      const int first = std::max(0, static_cast<int>(nearest) - reach);
      const int last = std::min(n - 1, static_cast<int>(nearest) + reach);
      for (int i = first; i <= last; ++i) {
        Slice& s = slices[static_cast<std::size_t>(i)];
        if (std::abs(h - s.h) <= 0.5 * o.thickness_mm) {
          (is_b ? s.b : s.a).emplace_back(d.dot(basis.ex), d.dot(basis.ez));
          if (weighted) (is_b ? s.wb : s.wa).push_back((is_b ? weight_b : weight_a)[k]);
        }
      }
    }
  };
  bin(pair_a, false);
  bin(pair_b, true);
  return slices;
}

// Keeps the middle of each arc of a slice (facing its pair): points more than max_angle (rad)
// from the arc's mean direction seen from the slice's centre are left out.
void KeepArcMiddles(Slice& s, const double shift[2], double max_angle) {
  for (const bool is_b : {false, true}) {
    std::vector<Eigen::Vector2d>& set = is_b ? s.b : s.a;
    std::vector<double>& w = is_b ? s.wb : s.wa;
    const Eigen::Vector2d offset =
        is_b ? Eigen::Vector2d(shift[0], shift[1]) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d centre(s.circle[0], s.circle[1]);
    Eigen::Vector2d mean_dir = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : set) mean_dir += (p + offset - centre).normalized();
    const double mid = std::atan2(mean_dir.y(), mean_dir.x());
    std::size_t kept = 0;
    for (std::size_t i = 0; i < set.size(); ++i) {
      const Eigen::Vector2d q = set[i] + offset - centre;
      if (std::abs(std::remainder(std::atan2(q.y(), q.x()) - mid, 2. * M_PI)) > max_angle) continue;
      if (!w.empty()) w[kept] = w[i];
      set[kept++] = set[i];
    }
    set.resize(kept);
    if (!w.empty()) w.resize(kept);
  }
}

// The geometric fit of one frame's pairs: the slices and the shared unknowns (shift and oval
// term in the horizontal basis), fitted in rounds.
class StaggerFit {
 public:
  StaggerFit(std::vector<Slice> slices, const StaggerOptions& o)
      : slices_(std::move(slices)), o_(o) {}

  // The start: each pair's arc of a slice fitted alone (algebraic, Kasa); the shift starts at
  // the median over the slices of the two centres' difference (so round 0 starts near the
  // answer instead of at zero) or at `start`, each slice's circle at the fit of both arcs with
  // it applied, its arcs cut to their middles. Returns the slices used (0: none has
  // min_points_per_pair of each pair).
  int Start(const std::optional<StaggerStart>& start);
  // Rounds: fit, then leave out points far from their circle (stereo streaks at the
  // silhouettes sit on one side of each pair's arc and would bias the shift), fit again.
  void Fit(const std::optional<StaggerStart>& start, StaggerResult& out);

 private:
  double Residual(const Slice& s, const Eigen::Vector2d& p, bool moved) const {
    return SectionResidual(p.x(), p.y(), moved, o_.ovalization, s.circle, oval_, shift_);
  }
  ceres::Solver::Summary Round(int round, bool last, double limit, StaggerResult& out);
  double NextLimit() const;

  struct Used {
    const Slice* slice;
    const Eigen::Vector2d* point;
    bool moved;
  };
  std::vector<Slice> slices_;
  const StaggerOptions& o_;
  double shift_[2] = {0., 0.};
  double oval_[2] = {0., 0.};  // shared by all slices
  std::vector<Used> used_;     // the points of the last round's fit
};

int StaggerFit::Start(const std::optional<StaggerStart>& start) {
  std::vector<Eigen::Vector2d> centre_offsets;
  for (Slice& s : slices_) {
    if (static_cast<int>(s.a.size()) < o_.min_points_per_pair ||
        static_cast<int>(s.b.size()) < o_.min_points_per_pair) {
      s.a.clear();
      continue;
    }
    centre_offsets.push_back(KasaOf({&s.a}, {}).head<2>() - KasaOf({&s.b}, {}).head<2>());
  }
  if (centre_offsets.empty()) return 0;
  shift_[0] = MedianOf(centre_offsets, 0), shift_[1] = MedianOf(centre_offsets, 1);
  if (start) {
    shift_[0] = start->shift.x(), shift_[1] = start->shift.y();
    if (o_.ovalization) oval_[0] = start->oval.x(), oval_[1] = start->oval.y();
  }
  int used = 0;
  for (Slice& s : slices_) {
    if (s.a.empty()) continue;
    const Eigen::Vector3d c = KasaOf({&s.a, &s.b}, Eigen::Vector2d(shift_[0], shift_[1]));
    for (int k = 0; k < 3; ++k) s.circle[k] = c[k];
    KeepArcMiddles(s, shift_, o_.max_arc_angle_deg * M_PI / 180.);
    ++used;
  }
  return used;
}

// One round's fit of the points within `limit` of their section (round 0: a quarter of them,
// circles only); the last round also gives the shift's covariance.
ceres::Solver::Summary StaggerFit::Round(int round, bool last, double limit, StaggerResult& out) {
  ceres::Problem problem;
  std::map<ceres::ResidualBlockId, int> cluster_of;  // the covariance's clusters
  used_.clear();
  for (std::size_t si = 0; si < slices_.size(); ++si) {
    Slice& s = slices_[si];
    if (s.a.empty()) continue;
    for (int k = 0; k < 2; ++k) {
      const auto& set = k == 0 ? s.a : s.b;
      // Round 0 only finds the circles for the trimming: a quarter of the points.
      const std::size_t cap = round == 0 ? std::max(3, o_.max_points_per_pair / 4)
                                         : static_cast<std::size_t>(o_.max_points_per_pair);
      const std::size_t step = std::max<std::size_t>(1, (set.size() + cap - 1) / cap);
      const std::vector<double>& weights = k == 0 ? s.wa : s.wb;
      std::vector<Eigen::Vector2d> arc;
      std::vector<double> arc_weights;
      for (std::size_t i = 0; i < set.size(); i += step) {
        if (std::abs(Residual(s, set[i], k == 1)) > limit) continue;
        used_.push_back({&s, &set[i], k == 1});
        arc.push_back(set[i]);
        if (!weights.empty()) arc_weights.push_back(weights[i]);
      }
      if (arc.empty()) continue;
      const ceres::ResidualBlockId id = problem.AddResidualBlock(
          new ArcCost(std::move(arc), std::move(arc_weights), k == 1, o_.ovalization, o_.huber_mm),
          nullptr, s.circle, oval_, shift_);
      cluster_of[id] = 2 * static_cast<int>(si / std::max(1, o_.covariance_cluster_slices)) + k;
    }
  }
  if ((!o_.ovalization || round == 0) && problem.HasParameterBlock(oval_)) {
    problem.SetParameterBlockConstant(oval_);
  }
  ceres::Solver::Options so;
  // The circles are eliminated (Schur) and leave a 4x4 system: dense is fastest, and one
  // thread, as the uncorrected method is measured on the other core meanwhile.
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = 100;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (o_.covariance && last) out.fit_covariance = ShiftCovariance(problem, shift_, cluster_of);
  return summary;
}

// The next round's inlier limit: 3 robust sigmas (1.4826 MAD) of every point's residual, at
// least 0.5 mm.
double StaggerFit::NextLimit() const {
  std::vector<double> dev;
  for (const Slice& s : slices_) {
    if (s.a.empty()) continue;
    for (int k = 0; k < 2; ++k) {
      for (const auto& p : k == 0 ? s.a : s.b) dev.push_back(std::abs(Residual(s, p, k == 1)));
    }
  }
  std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end());
  return std::max(3. * 1.4826 * dev[dev.size() / 2], 0.5);
}

void StaggerFit::Fit(const std::optional<StaggerStart>& start, StaggerResult& out) {
  double limit = start ? start->limit_mm : 1e30;
  ceres::Solver::Summary summary;
  // Round 0 fits circles only (the ovalization held at 0): from a zero start the shift and
  // the oval term can trade for each other when the shift is large (a 6 mm shift converged
  // to 0.5 mm once); the later rounds free the oval term from that circle solution.
  // From a known start: the last round alone.
  const int rounds = o_.ovalization ? 4 : 3;
  for (int round = start ? rounds - 1 : 0; round < rounds; ++round) {
    summary = Round(round, round + 1 == rounds, limit, out);
    out.solution.limit_mm = limit;  // the limit this round's fit used
    limit = NextLimit();
  }
  out.ok = summary.IsSolutionUsable();
  out.message = summary.BriefReport();
  out.solution.shift = Eigen::Vector2d(shift_[0], shift_[1]);
  out.solution.oval = Eigen::Vector2d(oval_[0], oval_[1]);
  double sum2 = 0.;
  for (const Used& u : used_) sum2 += std::pow(Residual(*u.slice, *u.point, u.moved), 2);
  out.rms_mm = std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, used_.size())));
  out.huber_cost_mm = std::sqrt(2. * summary.final_cost / std::max(1, summary.num_residuals));
}

}  // namespace

StaggerResult EstimateStagger(const std::vector<Eigen::Vector3f>& pair_a,
                              const std::vector<Eigen::Vector3f>& pair_b,
                              const Eigen::Vector3d& base, const Eigen::Vector3d& up_in,
                              const StaggerOptions& o, const StaggerSigmas& sigmas,
                              const std::optional<StaggerStart>& start) {
  StaggerResult out;
  const Eigen::Vector3d up = up_in.normalized();
  const HorizontalBasis basis = HorizontalBasisOf(up);
  const auto [weight_a, weight_b] = Weights(sigmas, pair_a.size(), pair_b.size());
  StaggerFit fit(BinSlices(pair_a, pair_b, base, up, basis, o, weight_a, weight_b), o);
  out.slices_used = fit.Start(start);
  if (out.slices_used == 0) {
    out.message = fmt::format("no slice between {:g} and {:g} mm has {} points from both pairs",
                              o.from_height_mm, o.to_height_mm, o.min_points_per_pair);
    return out;
  }
  fit.Fit(start, out);
  const Eigen::Vector2d& s = out.solution.shift;
  out.shift = s.x() * basis.ex + s.y() * basis.ez;
  return out;
}

}  // namespace tubescope
