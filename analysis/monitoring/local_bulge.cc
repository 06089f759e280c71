#include "analysis/monitoring/local_bulge.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "analysis/fit/circle_fit.h"
#include "analysis/surface/radial_map.h"
#include "core/util/options.h"

namespace tubescope {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double Mad(const std::vector<double>& v, double centre) {
  std::vector<double> d;
  d.reserve(v.size());
  for (double x : v) d.push_back(std::abs(x - centre));
  return 1.4826 * Median(std::move(d));
}

struct RowCentre {
  double h;
  Eigen::Vector2d c;
};

// x(h), z(h) polynomials through the row centres, robustly: least median of squares over
// random minimal sets of rows (seeded, so the same mesh gives the same axis) finds the curve
// most rows lie on, even when a bulge near the end of the range would bend a least-squares
// cubic towards its side-shifted rows; then rounds of Tukey's biweight from there, which give
// those rows no weight. The scale is the MAD of the centres' distances to the curve.
class AxisCurve {
 public:
  AxisCurve(const std::vector<RowCentre>& rows, int degree) : degree_(degree) {
    double lo = 1e30, hi = -1e30;
    for (const RowCentre& r : rows) lo = std::min(lo, r.h), hi = std::max(hi, r.h);
    mid_ = 0.5 * (lo + hi);
    half_ = std::max(1., 0.5 * (hi - lo));
    std::vector<double> w = LeastMedianStart(rows);
    for (int round = 0; round < 8; ++round) {
      Solve(rows, w);
      const std::vector<double> d = Distances(rows);
      const double s = std::max(0.01, Mad(d, 0.));
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const double u = d[i] / (4.685 * s);
        w[i] = u < 1. ? (1. - u * u) * (1. - u * u) : 0.;
      }
    }
    Solve(rows, w);
  }
  Eigen::Vector2d At(double h) const {
    const Eigen::VectorXd b = Basis(h);
    return {b.dot(x_), b.dot(z_)};
  }

 private:
  Eigen::VectorXd Basis(double h) const {
    Eigen::VectorXd b(degree_ + 1);
    const double t = (h - mid_) / half_;
    b[0] = 1.;
    for (int k = 1; k <= degree_; ++k) b[k] = b[k - 1] * t;
    return b;
  }
  std::vector<double> Distances(const std::vector<RowCentre>& rows) const {
    std::vector<double> d;
    for (const RowCentre& r : rows) d.push_back((r.c - At(r.h)).norm());
    return d;
  }
  // Weights 1 for the rows within 2.5 robust sigmas of the best of 400 minimal fits.
  std::vector<double> LeastMedianStart(const std::vector<RowCentre>& rows) {
    const std::size_t n = rows.size(), m = static_cast<std::size_t>(degree_ + 1);
    std::mt19937 rng(20);
    std::uniform_int_distribution<std::size_t> pick(0, n - 1);
    std::vector<double> w(n, 0.), best_w(n, 1.);
    double best = 1e30;
    for (int trial = 0; trial < 400; ++trial) {
      std::fill(w.begin(), w.end(), 0.);
      for (std::size_t k = 0; k < m; ++k) w[pick(rng)] = 1.;
      if (static_cast<std::size_t>(std::count(w.begin(), w.end(), 1.)) < m) continue;
      Solve(rows, w);
      const std::vector<double> d = Distances(rows);
      const double med = Median(d);
      if (med < best) {
        best = med;
        const double cut = 2.5 * std::max(0.01, 1.4826 * med);
        for (std::size_t i = 0; i < n; ++i) best_w[i] = d[i] <= cut ? 1. : 0.;
      }
    }
    return best_w;
  }
  void Solve(const std::vector<RowCentre>& rows, const std::vector<double>& w) {
    const int n = degree_ + 1;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd bx = Eigen::VectorXd::Zero(n), bz = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Eigen::VectorXd b = Basis(rows[i].h);
      A += w[i] * b * b.transpose();
      bx += w[i] * rows[i].c.x() * b;
      bz += w[i] * rows[i].c.y() * b;
    }
    A.diagonal().array() += 1e-9;
    const auto ldlt = A.ldlt();
    x_ = ldlt.solve(bx);
    z_ = ldlt.solve(bz);
  }

  int degree_;
  double mid_ = 0., half_ = 1.;
  Eigen::VectorXd x_, z_;
};

struct Grid {
  double height0 = 0., step = 5., angle_step = 4.;
  int rows = 0, cols = 0;
  int Row(double h) const { return static_cast<int>(std::floor((h - height0) / step)); }
  int Col(double x, double z) const {
    double a = std::atan2(z, x) * 180. / M_PI;
    if (a < 0.) a += 360.;
    return std::min(cols - 1, static_cast<int>(a / angle_step));
  }
  std::size_t Index(int r, int c) const { return static_cast<std::size_t>(r) * cols + c; }
};

// Means over windows of the bin map (NaN where fewer than 7/9 of the window is filled or its
// centre is empty); the angle wraps.
std::vector<double> WindowMeans(const Grid& g, const std::vector<double>& bins, int wr, int wc) {
  std::vector<double> out(bins.size(), kNaN);
  const int hr = wr / 2, hc = wc / 2, need = (7 * wr * wc + 8) / 9;
  for (int r = hr; r + hr < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      if (!std::isfinite(bins[g.Index(r, c)])) continue;
      double s = 0.;
      int n = 0;
      for (int dr = -hr; dr <= hr; ++dr) {
        for (int dc = -hc; dc <= hc; ++dc) {
          const double v = bins[g.Index(r + dr, (c + dc + g.cols) % g.cols)];
          if (std::isfinite(v)) s += v, ++n;
        }
      }
      if (n >= need) out[g.Index(r, c)] = s / n;
    }
  }
  return out;
}

// A parabola through (-1, a), (0, b), (1, c) of window means: its vertex's offset, and the
// peak of the function under the windows: a mean over 3 samples of a quadratic f is f + f''/3
// at the centre, so the window's averaging is taken back out. Nothing where not a peak.
struct Peak1d {
  double offset = 0., lift = 0.;
};
Peak1d ParabolaPeak(double a, double b, double c, int window) {
  const double d = a - 2. * b + c;
  if (!std::isfinite(a) || !std::isfinite(c) || d >= 0.) return {};
  const double x = std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
  // The vertex's value above b; a mean over `window` samples of f''k^2/2 is f''(w^2 - 1)/24.
  return {x, -0.5 * d * x * x - (window * window - 1) / 24. * d};
}

}  // namespace

void LocalBulgeOptions::Check() const {
  options::ExpectInRange("angle_step_deg", angle_step_deg, 0.1, 45.);
  options::ExpectPositive("height_step_mm", height_step_mm);
  options::Expect(max_height_mm > min_height_mm, "max_height_mm", max_height_mm,
                  "a height above min_height_mm");
  options::ExpectInRange("axis_degree", axis_degree, 1, 5);
  options::ExpectInRange("min_row_points", min_row_points, 5, 1000000);
  options::ExpectPositive("max_abs_deviation_mm", max_abs_deviation_mm);
  options::Expect(window_rows >= 1 && window_rows % 2 == 1, "window_rows", window_rows,
                  "an odd number of rows");
  options::Expect(window_cols >= 1 && window_cols % 2 == 1, "window_cols", window_cols,
                  "an odd number of columns");
  options::ExpectPositive("noise_k", noise_k);
}

double RadiusProfile::At(double height_mm, double angle_deg) const {
  const int r = static_cast<int>(std::floor((height_mm - height0_mm) / height_step_mm));
  const int c = static_cast<int>(std::floor(angle_deg / angle_step_deg));
  const bool row = r >= 0 && r < static_cast<int>(radius_mm.size());
  if (row && c >= 0 && c < cols) {
    const double v = bin_radius_mm[static_cast<std::size_t>(r) * cols + c];
    if (std::isfinite(v)) return v;
  }
  if (row && std::isfinite(radius_mm[r])) return radius_mm[r];
  double s = 0.;
  int n = 0;
  for (double v : radius_mm) {
    if (std::isfinite(v)) s += v, ++n;
  }
  return n ? s / n : kNaN;
}

namespace {

// The mesh's vertex indices per row of `g` between h_lo and h_hi.
std::vector<std::vector<std::size_t>> RowVertices(const TriangleMesh& mesh, const Grid& g,
                                                  double h_lo, double h_hi) {
  std::vector<std::vector<std::size_t>> rows(g.rows);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    if (v.y() < h_lo || v.y() > h_hi) continue;
    const int r = g.Row(v.y());
    if (r >= 0 && r < g.rows) rows[r].push_back(i);
  }
  return rows;
}

// Each row's centre: a robust circle through its vertices (rows with too few skipped).
std::vector<RowCentre> RowCentres(const TriangleMesh& mesh, const Grid& g,
                                  const std::vector<std::vector<std::size_t>>& row_vertices,
                                  const LocalBulgeOptions& o) {
  std::vector<RowCentre> centres;
  CircleFitOptions co;
  co.min_points = static_cast<std::size_t>(o.min_row_points);
  for (int r = 0; r < g.rows; ++r) {
    if (static_cast<int>(row_vertices[r].size()) < o.min_row_points) continue;
    std::vector<Eigen::Vector2d> pts;
    for (std::size_t i : row_vertices[r]) {
      pts.emplace_back(mesh.vertices[i].x(), mesh.vertices[i].z());
    }
    const CircleFit fit = FitCircle(pts, co);
    if (fit.ok) centres.push_back({g.height0 + (r + 0.5) * g.step, fit.centre});
  }
  return centres;
}

// The mesh about the local axis: each vertex moved by the axis' offset at its height, and its
// radius from the axis.
struct LocalMesh {
  TriangleMesh mesh;
  std::vector<double> rho;
};

LocalMesh AboutLocalAxis(const TriangleMesh& mesh,
                         const std::vector<std::vector<std::size_t>>& row_vertices,
                         const AxisCurve& axis) {
  LocalMesh local;
  for (const std::vector<std::size_t>& row : row_vertices) {
    for (std::size_t i : row) {
      const Eigen::Vector3f& v = mesh.vertices[i];
      const Eigen::Vector2d q = Eigen::Vector2d(v.x(), v.z()) - axis.At(v.y());
      local.mesh.vertices.emplace_back(static_cast<float>(q.x()), v.y(), static_cast<float>(q.y()));
      local.rho.push_back(q.norm());
    }
  }
  return local;
}

// The local mesh's radii binned as the radial map bins deviations: this frame's shape (a
// reference for later frames); leaves `local`'s deviations from its median radius.
RadiusProfile ShapeOf(LocalMesh& local, const RadialMapOptions& ro, int min_row_points) {
  const double r0 = Median(local.rho);  // the map keeps deviations near 0: it drops |d| > limit
  local.mesh.deviation_mm.resize(local.rho.size());
  for (std::size_t k = 0; k < local.rho.size(); ++k) {
    local.mesh.deviation_mm[k] = static_cast<float>(local.rho[k] - r0);
  }
  const RadialMap shape = UnwrapMesh(local.mesh, ro);
  RadiusProfile profile;
  profile.height0_mm = shape.height0_mm;
  profile.height_step_mm = shape.height_step_mm;
  profile.angle_step_deg = shape.angle_step_deg;
  profile.cols = shape.cols;
  for (float d : shape.deviation) profile.bin_radius_mm.push_back(d + r0);  // NaN stays
  std::vector<std::vector<double>> radii(shape.rows);
  for (std::size_t k = 0; k < local.rho.size(); ++k) {
    const int r = static_cast<int>(
        std::floor((local.mesh.vertices[k].y() - shape.height0_mm) / shape.height_step_mm));
    if (r >= 0 && r < shape.rows) radii[r].push_back(local.rho[k]);
  }
  for (std::vector<double>& row : radii) {
    profile.radius_mm.push_back(
        static_cast<int>(row.size()) >= min_row_points ? Median(std::move(row)) : kNaN);
  }
  return profile;
}

// The bulge: the largest window mean of the deviations from `ref`'s shape, refined by a
// parabola along each direction; !ok when too few windows are filled.
void FindPeak(LocalMesh& local, const RadiusProfile& ref, const RadialMapOptions& ro, Grid g,
              const LocalBulgeOptions& o, LocalBulge& out) {
  for (std::size_t k = 0; k < local.rho.size(); ++k) {
    const Eigen::Vector3f& v = local.mesh.vertices[k];
    double a = std::atan2(v.z(), v.x()) * 180. / M_PI;
    local.mesh.deviation_mm[k] =
        static_cast<float>(local.rho[k] - ref.At(v.y(), a < 0. ? a + 360. : a));
  }
  const RadialMap map = UnwrapMesh(local.mesh, ro);
  g.height0 = map.height0_mm;
  g.rows = map.rows;
  g.cols = map.cols;
  const std::vector<double> filled(map.deviation.begin(), map.deviation.end());
  const std::vector<double> win = WindowMeans(g, filled, o.window_rows, o.window_cols);
  std::vector<double> values;
  std::size_t best = 0;
  for (std::size_t k = 0; k < win.size(); ++k) {
    if (!std::isfinite(win[k])) continue;
    if (values.empty() || win[k] > win[best]) best = k;
    values.push_back(win[k]);
  }
  if (values.size() < 20) {
    out.message = "too few filled windows on the radial map";
    return;
  }
  const int br = static_cast<int>(best / g.cols), bc = static_cast<int>(best % g.cols);
  auto at = [&](int r, int c) {
    return r < 0 || r >= g.rows ? kNaN : win[g.Index(r, (c + g.cols) % g.cols)];
  };
  const Peak1d pr = ParabolaPeak(at(br - 1, bc), win[best], at(br + 1, bc), o.window_rows);
  const Peak1d pc = ParabolaPeak(at(br, bc - 1), win[best], at(br, bc + 1), o.window_cols);
  out.ok = true;
  out.window_mm = win[best];
  out.amplitude_mm = win[best] + pr.lift + pc.lift;
  out.height_mm = g.height0 + (br + 0.5 + pr.offset) * g.step;
  out.angle_deg = std::fmod((bc + 0.5 + pc.offset) * g.angle_step + 360., 360.);
  out.median_mm = Median(values);
  out.noise_mm = Mad(values, out.median_mm);
}

}  // namespace

LocalBulge MeasureLocalBulge(const TriangleMesh& mesh,
                             const std::optional<RadiusProfile>& reference,
                             const LocalBulgeOptions& o) {
  o.Check();
  LocalBulge out;
  const auto [h_lo, h_hi] = HeightSpan(mesh, o.min_height_mm, o.max_height_mm);
  Grid g;
  g.step = o.height_step_mm;
  g.angle_step = o.angle_step_deg;
  g.cols = static_cast<int>(std::ceil(360. / o.angle_step_deg));
  if (h_hi <= h_lo) {
    out.message = "the mesh has no vertices between the heights measured";
    return out;
  }
  g.height0 = std::floor(h_lo / g.step) * g.step;
  g.rows = static_cast<int>(std::ceil((h_hi - g.height0) / g.step));
  const auto row_vertices = RowVertices(mesh, g, h_lo, h_hi);
  const std::vector<RowCentre> centres = RowCentres(mesh, g, row_vertices, o);
  if (static_cast<int>(centres.size()) < 3 * (o.axis_degree + 1)) {
    out.message = "too few rows with a section's circle for the local axis";
    return out;
  }
  out.rows_used = static_cast<int>(centres.size());
  LocalMesh local = AboutLocalAxis(mesh, row_vertices, AxisCurve(centres, o.axis_degree));
  RadialMapOptions ro;
  ro.angle_step_deg = o.angle_step_deg;
  ro.height_step_mm = o.height_step_mm;
  ro.min_height_mm = h_lo;
  ro.max_height_mm = h_hi + 1e-6;
  ro.max_abs_deviation_mm = o.max_abs_deviation_mm;
  out.profile = ShapeOf(local, ro, o.min_row_points);
  out.is_reference = !reference || reference->empty();
  const RadiusProfile& ref = out.is_reference ? out.profile : *reference;
  FindPeak(local, ref, ro, g, o, out);
  return out;
}

BulgeBand FindBulgeBand(const std::vector<LocalBulge>& bulges, int baseline_frames, double k) {
  BulgeBand band;
  band.k = k;
  std::vector<double> a;
  for (const LocalBulge& b : bulges) {
    if (static_cast<int>(a.size()) >= baseline_frames) break;
    if (b.ok && !b.is_reference) a.push_back(b.amplitude_mm);
  }
  if (a.size() < 2) return band;
  band.baseline_frames = static_cast<int>(a.size());
  band.baseline_mm = Median(a);
  band.spread_mm = Mad(a, band.baseline_mm);
  return band;
}

std::optional<BulgeOnset> FindBulgeOnset(const std::vector<int>& frames,
                                         const std::vector<LocalBulge>& bulges,
                                         const BulgeBand& band) {
  if (band.baseline_frames == 0) return std::nullopt;
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t pending = kNone;  // beyond, waiting for the next measured frame
  int seen = 0;                 // measured frames after the reference
  for (std::size_t i = 0; i < bulges.size() && i < frames.size(); ++i) {
    if (!bulges[i].ok || bulges[i].is_reference) continue;
    if (++seen <= band.baseline_frames) continue;
    if (!band.Beyond(bulges[i])) {
      pending = kNone;
      continue;
    }
    if (pending != kNone) return BulgeOnset{pending, frames[pending]};
    pending = i;
  }
  return std::nullopt;
}

}  // namespace tubescope
