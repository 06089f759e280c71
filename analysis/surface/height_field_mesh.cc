#include "analysis/surface/height_field_mesh.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

namespace tubescope {
namespace {

constexpr std::size_t kMaxCells = 8'000'000;

// Median of v (reordered).
float Median(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The radius of one cell: the median, then the mean of the radii within 3 MADs of it.
float RobustRadius(const float* r, std::size_t n, std::vector<float>& scratch) {
  scratch.assign(r, r + n);
  const float median = Median(scratch);
  for (std::size_t i = 0; i < n; ++i) scratch[i] = std::abs(r[i] - median);
  const float limit = 3.f * 1.4826f * Median(scratch);
  double sum = 0.;
  int used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(r[i] - median) <= limit) sum += r[i], ++used;
  }
  return used > 0 ? static_cast<float>(sum / used) : median;
}

// The grid: cell (k, j) at angle k * dθ (k = 0..n_theta-1, wrapping) and height (j0 + j) * cell.
struct Grid {
  int n_theta = 0, n_h = 0, j0 = 0;
  double cell_mm = 1., dtheta = 1.;
  std::vector<float> radius;  // per cell
  std::vector<char> seen;     // per cell
  std::vector<int> points;    // per cell, the points its radius stands for
  std::size_t Index(int k, int j) const {
    return static_cast<std::size_t>(j) * n_theta + static_cast<std::size_t>(k);
  }
  int Wrap(int k) const { return (k % n_theta + n_theta) % n_theta; }
};

// Point-weighted mean of the seen cells' radii within `w` cells (wrapping around the axis);
// with `quadratic`, the value at the cell of a point-weighted fit r = c0 + c1 dh + c2 dh^2 +
// c3 ds over 2w rows either side and w columns (a mean flattens the bulge's curvature along the
// height by about 9 c2 with w = 2; the fit keeps it), the mean where the rows do not reach
// both sides of the cell. Separable: each row's sums over the columns first (weights p, p dk,
// p dk^2, p r, p r dk), then the rows' moments in dj.
void Smooth(Grid& g, int w, bool quadratic) {
  struct RowSums {
    double p = 0., pk = 0., pkk = 0., pr = 0., prk = 0.;
  };
  std::vector<RowSums> rows(g.radius.size());
  for (int j = 0; j < g.n_h; ++j) {
    for (int k = 0; k < g.n_theta; ++k) {
      RowSums& a = rows[g.Index(k, j)];
      for (int dk = -w; dk <= w; ++dk) {
        const std::size_t n = g.Index(g.Wrap(k + dk), j);
        if (!g.seen[n]) continue;
        const double p = g.points[n], pr = p * g.radius[n];
        a.p += p, a.pk += p * dk, a.pkk += p * dk * dk, a.pr += pr, a.prk += pr * dk;
      }
    }
  }
  std::vector<float> out = g.radius;
  const int reach = quadratic ? 2 * w : w;
  for (int j = 0; j < g.n_h; ++j) {
    for (int k = 0; k < g.n_theta; ++k) {
      const std::size_t c = g.Index(k, j);
      if (!g.seen[c]) continue;
      double sum = 0., weight = 0.;
      double m[5] = {0., 0., 0., 0., 0.};  // sum p dj^i
      double mk[3] = {0., 0., 0.};         // sum p dk dj^i
      double mr[3] = {0., 0., 0.};         // sum p r dj^i
      double kk = 0., rk = 0.;
      bool below = false, above = false;
      for (int dj = -reach; dj <= reach; ++dj) {
        const int jj = j + dj;
        if (jj < 0 || jj >= g.n_h) continue;
        const RowSums& a = rows[g.Index(k, jj)];
        if (a.p == 0.) continue;
        if (std::abs(dj) <= w) sum += a.pr, weight += a.p;
        if (!quadratic) continue;
        double x = 1.;
        for (int i = 0; i < 5; ++i, x *= dj) {
          m[i] += a.p * x;
          if (i < 3) mk[i] += a.pk * x, mr[i] += a.pr * x;
        }
        kk += a.pkk, rk += a.prk;
        below |= dj<0, above |= dj> 0;
      }
      out[c] = static_cast<float>(sum / weight);
      if (!(quadratic && below && above)) continue;
      Eigen::Matrix4d normal;
      normal << m[0], m[1], m[2], mk[0], m[1], m[2], m[3], mk[1], m[2], m[3], m[4], mk[2], mk[0],
          mk[1], mk[2], kk;
      const Eigen::Vector4d rhs(mr[0], mr[1], mr[2], rk);
      const Eigen::LDLT<Eigen::Matrix4d> ldlt(normal);
      const Eigen::Vector4d coef = ldlt.solve(rhs);
      if (ldlt.info() == Eigen::Success && std::isfinite(coef[0]))
        out[c] = static_cast<float>(coef[0]);
    }
  }
  g.radius = std::move(out);
}

// Drops the cells without a seen 8-neighbour, and those whose radius is more than `limit`
// from the median of their seen 8-neighbours (at least 3 of them).
void DropSpikes(Grid& g, double limit) {
  std::vector<std::size_t> drop;
  std::vector<float> neighbours;
  for (int j = 0; j < g.n_h; ++j) {
    for (int k = 0; k < g.n_theta; ++k) {
      const std::size_t c = g.Index(k, j);
      if (!g.seen[c]) continue;
      neighbours.clear();
      for (int dj = -1; dj <= 1; ++dj) {
        for (int dk = -1; dk <= 1; ++dk) {
          const int jj = j + dj;
          if ((dj == 0 && dk == 0) || jj < 0 || jj >= g.n_h) continue;
          const std::size_t n = g.Index(g.Wrap(k + dk), jj);
          if (g.seen[n]) neighbours.push_back(g.radius[n]);
        }
      }
      if (neighbours.empty() ||
          (neighbours.size() >= 3 && std::abs(g.radius[c] - Median(neighbours)) > limit)) {
        drop.push_back(c);
      }
    }
  }
  for (std::size_t c : drop) g.seen[c] = 0;
}

// Interpolates runs of at most `max_gap` unseen cells bounded by seen cells on both ends,
// around each ring (wrapping) and along each line of constant angle; a cell filled both ways
// gets the mean.
void FillGaps(Grid& g, int max_gap) {
  std::vector<double> sum(g.radius.size(), 0.);
  std::vector<int> count(g.radius.size(), 0);
  auto fill = [&](std::size_t a, std::size_t b, int gap, auto cell_at) {
    for (int s = 1; s <= gap; ++s) {
      const double t = static_cast<double>(s) / (gap + 1);
      const std::size_t c = cell_at(s);
      sum[c] += (1. - t) * g.radius[a] + t * g.radius[b];
      ++count[c];
    }
  };
  for (int j = 0; j < g.n_h; ++j) {
    std::vector<int> ks;
    for (int k = 0; k < g.n_theta; ++k) {
      if (g.seen[g.Index(k, j)]) ks.push_back(k);
    }
    for (std::size_t i = 0; i < ks.size(); ++i) {
      const int k0 = ks[i];
      const int k1 = i + 1 < ks.size() ? ks[i + 1] : ks[0] + g.n_theta;
      const int gap = k1 - k0 - 1;
      if (gap < 1 || gap > max_gap) continue;
      fill(g.Index(k0, j), g.Index(g.Wrap(k1), j), gap,
           [&](int s) { return g.Index(g.Wrap(k0 + s), j); });
    }
  }
  for (int k = 0; k < g.n_theta; ++k) {
    int last = -1;
    for (int j = 0; j < g.n_h; ++j) {
      if (!g.seen[g.Index(k, j)]) continue;
      const int gap = j - last - 1;
      if (last >= 0 && gap >= 1 && gap <= max_gap) {
        fill(g.Index(k, last), g.Index(k, j), gap,
             [&, last](int s) { return g.Index(k, last + s); });
      }
      last = j;
    }
  }
  for (std::size_t c = 0; c < g.radius.size(); ++c) {
    if (!g.seen[c] && count[c] > 0) {
      g.radius[c] = static_cast<float>(sum[c] / count[c]);
      g.seen[c] = 1;
    }
  }
}

// Triangles between the seen cells, oriented outward (normal away from the axis).
void Triangulate(const Grid& g, const Eigen::Vector3d& a, const Eigen::Vector3d& d,
                 const Eigen::Vector3d& u, const Eigen::Vector3d& v, TriangleMesh& mesh) {
  std::vector<int> vertex(g.radius.size(), -1);
  for (int j = 0; j < g.n_h; ++j) {
    const double h = (g.j0 + j) * g.cell_mm;
    for (int k = 0; k < g.n_theta; ++k) {
      const std::size_t c = g.Index(k, j);
      if (!g.seen[c]) continue;
      const double th = k * g.dtheta;
      vertex[c] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(
          (a + h * d + g.radius[c] * (std::cos(th) * u + std::sin(th) * v)).cast<float>());
    }
  }
  const bool closed_ring = g.n_theta >= 3;
  for (int j = 0; j + 1 < g.n_h; ++j) {
    for (int k = 0; k < g.n_theta; ++k) {
      if (k + 1 == g.n_theta && !closed_ring) break;
      const int k1 = g.Wrap(k + 1);
      const int A = vertex[g.Index(k, j)], B = vertex[g.Index(k, j + 1)];
      const int C = vertex[g.Index(k1, j)], D = vertex[g.Index(k1, j + 1)];
      const int seen = (A >= 0) + (B >= 0) + (C >= 0) + (D >= 0);
      if (seen < 3) continue;
      if (seen == 4) {
        mesh.faces.emplace_back(A, B, C);
        mesh.faces.emplace_back(C, B, D);
      } else if (A < 0) {
        mesh.faces.emplace_back(C, B, D);
      } else if (B < 0) {
        mesh.faces.emplace_back(A, D, C);
      } else if (C < 0) {
        mesh.faces.emplace_back(A, B, D);
      } else {
        mesh.faces.emplace_back(A, B, C);
      }
    }
  }
}

}  // namespace

void HeightFieldOptions::Check() const {
  options::ExpectInRange("cell_mm", cell_mm, 0.1, 1000.);
  options::ExpectInRange("min_cell_points", min_cell_points, 1, 100000);
  options::ExpectInRange("smooth_cells", smooth_cells, 0, 100);
  options::ExpectInRange("max_gap_cells", max_gap_cells, 0, 1000);
  options::ExpectPositive("spike_mm", spike_mm);
  options::ExpectPositive("max_deviation_mm", max_deviation_mm);
  options::ExpectInRange("min_fragment_fraction", min_fragment_fraction, 0., 1.);
}

MeshResult BuildHeightFieldMesh(const std::vector<Eigen::Vector3f>& points,
                                const Eigen::Vector3d& a, const Eigen::Vector3d& axis_dir,
                                const HeightFieldOptions& o) {
  MeshResult out;
  if (points.size() < 100) {
    out.message = fmt::format("{} points, too few to mesh", points.size());
    return out;
  }
  const Eigen::Vector3d d = axis_dir.normalized();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(d) * d;
  if (u.norm() < 1e-6) u = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(d) * d;
  u.normalize();
  const Eigen::Vector3d v = u.cross(d);  // for d = Y, u = X: v = Z

  // Cylindrical coordinates of every point.
  const std::size_t n = points.size();
  std::vector<float> r(n), theta(n), h(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points[i].cast<double>() - a;
    const double hh = p.dot(d);
    const Eigen::Vector3d q = p - hh * d;
    h[i] = static_cast<float>(hh);
    r[i] = static_cast<float>(q.norm());
    theta[i] = static_cast<float>(std::atan2(q.dot(v), q.dot(u)));
  }
  std::vector<float> scratch = r;
  const double median_r = Median(scratch);
  const auto [h_lo, h_hi] = std::minmax_element(h.begin(), h.end());

  Grid g;
  g.cell_mm = o.cell_mm;
  g.n_theta = std::max(8, 2 * static_cast<int>(std::lround(M_PI * median_r / o.cell_mm)));
  g.dtheta = 2. * M_PI / g.n_theta;
  g.j0 = static_cast<int>(std::floor(*h_lo / o.cell_mm + 0.5));
  g.n_h = static_cast<int>(std::floor(*h_hi / o.cell_mm + 0.5)) - g.j0 + 1;
  const std::size_t cells = static_cast<std::size_t>(g.n_theta) * g.n_h;
  if (cells > kMaxCells) {
    out.message =
        fmt::format("a {} x {} grid of {:g} mm cells is too large", g.n_theta, g.n_h, o.cell_mm);
    return out;
  }

  // Bin the radii by cell (counting sort), then one robust radius per cell.
  std::vector<std::uint32_t> cell_of(n), start(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = g.Wrap(static_cast<int>(std::lround(theta[i] / g.dtheta)));
    const int j = static_cast<int>(std::floor(h[i] / o.cell_mm + 0.5)) - g.j0;
    cell_of[i] = static_cast<std::uint32_t>(g.Index(k, j));
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  std::vector<float> binned(n);
  {
    std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) binned[next[cell_of[i]]++] = r[i];
  }
  g.radius.assign(cells, 0.f);
  g.seen.assign(cells, 0);
  g.points.assign(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    const std::size_t count = start[c + 1] - start[c];
    if (count < static_cast<std::size_t>(o.min_cell_points)) continue;
    g.radius[c] = RobustRadius(&binned[start[c]], count, scratch);
    if (std::abs(g.radius[c] - median_r) > o.max_deviation_mm) continue;
    g.seen[c] = 1;
    g.points[c] = static_cast<int>(count);
  }
  DropSpikes(g, o.spike_mm);
  if (o.smooth_cells > 0) Smooth(g, o.smooth_cells, o.keep_height_curvature);
  if (o.max_gap_cells > 0) FillGaps(g, o.max_gap_cells);
  Triangulate(g, a, d, u, v, out.mesh);
  out.faces_before_trim = out.mesh.faces.size();
  if (o.min_fragment_fraction > 0.) {
    std::tie(out.fragments_removed, out.fragment_faces_removed) =
        RemoveSmallFragments(out.mesh, o.min_fragment_fraction);
  }
  out.ok = !out.mesh.faces.empty();
  if (!out.ok) out.message = "no two neighbouring cells of the height field were seen";
  return out;
}

}  // namespace tubescope
