#include "analysis/surface/sections.h"

#include "analysis/fit/sigma_weights.h"

#include <cmath>

#include <fmt/core.h>

namespace tubescope {

void SectionOptions::Check() const {
  options::ExpectPositive("slab_mm", slab_mm);
  options::CheckWithin("circle", circle);
}

std::optional<double> MeshWidthAlongX(const TriangleMesh& mesh, double h) {
  const auto x = MeshCrossingsAlongX(mesh, h);
  if (!x) return std::nullopt;
  return x->first - x->second;
}

std::optional<std::pair<double, double>> MeshCrossingsAlongX(const TriangleMesh& mesh, double h) {
  // The laser line is the point (y, z) = (h, 0) of each triangle's projection on the YZ plane:
  // a triangle whose projection holds it (inclusive by a hair, so that a line through a vertex
  // or along an edge is met by the triangles there however they are rounded) meets the line at
  // that point's x.
  constexpr double kInside = -1e-9;
  double x_pos = -1e30, x_neg = 1e30;
  bool have_pos = false, have_neg = false;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    const double ab_y = b.y() - a.y(), ab_z = b.z() - a.z();
    const double ac_y = c.y() - a.y(), ac_z = c.z() - a.z();
    const double det = ab_y * ac_z - ab_z * ac_y;
    if (std::abs(det) < 1e-12) continue;  // seen edge-on from the laser's direction
    const double ap_y = h - a.y(), ap_z = -a.z();
    const double lb = (ap_y * ac_z - ap_z * ac_y) / det;
    const double lc = (ab_y * ap_z - ab_z * ap_y) / det;
    if (lb < kInside || lc < kInside || 1. - lb - lc < kInside) continue;
    const double x = a.x() + lb * (b.x() - a.x()) + lc * (c.x() - a.x());
    if (x >= 0.) {
      x_pos = std::max(x_pos, x);
      have_pos = true;
    } else {
      x_neg = std::min(x_neg, x);
      have_neg = true;
    }
  }
  if (!have_pos || !have_neg) return std::nullopt;
  return std::pair{x_pos, x_neg};
}

Section MeasureSection(const std::vector<Eigen::Vector3f>& points, double h,
                       const SectionOptions& o, std::span<const float> sigma) {
  if (sigma.size() != points.size()) sigma = {};
  Section s;
  s.height_mm = h;
  std::vector<Eigen::Vector2d> slab;
  std::vector<float> slab_sigma;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (std::abs(p.y() - h) > 0.5 * o.slab_mm) continue;
    slab.emplace_back(p.x(), p.z());
    if (!sigma.empty()) slab_sigma.push_back(sigma[i]);
  }
  s.slab_points = slab.size();
  const std::vector<double> weights = SigmaWeights(slab_sigma);  // the slab's median
  const CircleFit c = FitCircle(slab, o.circle, weights);
  if (c.ok) {
    s.fit_diameter_mm = 2. * c.radius_mm;
    s.fit_rms_mm = c.rms_mm;
    s.fit_radius_factor = c.radius_variance_factor;
  } else {
    s.note += fmt::format("circle fit in the {:g} mm slab: {}; ", o.slab_mm, c.message);
  }
  return s;
}

Section MeasureSection(const std::vector<Eigen::Vector3f>& points, const TriangleMesh& mesh,
                       double h, const SectionOptions& o, std::span<const float> sigma) {
  Section s = MeasureSection(points, h, o, sigma);
  s.mesh_width_mm = MeshWidthAlongX(mesh, h);
  if (!s.mesh_width_mm) s.note = "the mesh does not reach the laser line on both sides; " + s.note;
  return s;
}

}  // namespace tubescope
