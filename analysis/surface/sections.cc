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
  // Each triangle crossing the plane Y = h gives a segment; where the segment crosses Z = 0
  // it meets the laser line.
  double x_pos = -1e30, x_neg = 1e30;
  bool have_pos = false, have_neg = false;
  for (const Eigen::Vector3i& f : mesh.faces) {
    Eigen::Vector3d v[3];
    for (int k = 0; k < 3; ++k) v[k] = mesh.vertices[f[k]].cast<double>();
    Eigen::Vector2d pts[3];  // (x, z) where edges cross the plane
    int n = 0;
    for (int k = 0; k < 3 && n < 2; ++k) {
      const Eigen::Vector3d& a = v[k];
      const Eigen::Vector3d& b = v[(k + 1) % 3];
      const double da = a.y() - h, db = b.y() - h;
      if ((da < 0.) == (db < 0.) || da == db) continue;
      const double t = da / (da - db);
      const Eigen::Vector3d p = a + t * (b - a);
      pts[n++] = {p.x(), p.z()};
    }
    if (n < 2) continue;
    const double za = pts[0].y(), zb = pts[1].y();
    if ((za < 0.) == (zb < 0.) || za == zb) continue;
    const double t = za / (za - zb);
    const double x = pts[0].x() + t * (pts[1].x() - pts[0].x());
    if (x >= 0.) {
      x_pos = std::max(x_pos, x);
      have_pos = true;
    } else {
      x_neg = std::min(x_neg, x);
      have_neg = true;
    }
  }
  if (!have_pos || !have_neg) return std::nullopt;
  return x_pos - x_neg;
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
