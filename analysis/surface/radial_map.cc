#include "analysis/surface/radial_map.h"

#include <fmt/core.h>

#include <cmath>
#include <limits>

#include "core/util/error.h"

namespace tubescope {

void RadialMapOptions::Check() const {
  options::ExpectInRange("angle_step_deg", angle_step_deg, 0.01, 90.);
  options::ExpectPositive("height_step_mm", height_step_mm);
  options::Expect(max_height_mm > min_height_mm, "max_height_mm", max_height_mm,
                  fmt::format("a height above min_height_mm ({})", min_height_mm));
  options::ExpectInRange("min_samples", min_samples, 1, 1000000);
  options::ExpectPositive("max_abs_deviation_mm", max_abs_deviation_mm);
}

std::pair<double, double> HeightSpan(const TriangleMesh& mesh, double min_mm, double max_mm) {
  double lo = 1e30, hi = -1e30;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = std::min<double>(lo, v.y());
    hi = std::max<double>(hi, v.y());
  }
  return {std::max(lo, min_mm), std::min(hi, max_mm)};
}

RadialMap UnwrapMesh(const TriangleMesh& mesh, const RadialMapOptions& o) {
  o.Check();
  if (mesh.deviation_mm.size() != mesh.vertices.size()) {
    throw Error("radial map: the mesh has no per-vertex deviation");
  }
  const auto [h_min, h_max] = HeightSpan(mesh, o.min_height_mm, o.max_height_mm);
  RadialMap map;
  map.angle_step_deg = o.angle_step_deg;
  map.height_step_mm = o.height_step_mm;
  map.cols = static_cast<int>(std::ceil(360. / o.angle_step_deg));
  if (h_max <= h_min) return map;
  map.height0_mm = std::floor(h_min / o.height_step_mm) * o.height_step_mm;
  map.rows = static_cast<int>(std::ceil((h_max - map.height0_mm) / o.height_step_mm));
  std::vector<double> sum(static_cast<std::size_t>(map.rows) * map.cols, 0.);
  std::vector<int> n(sum.size(), 0);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    if (!(std::abs(mesh.deviation_mm[i]) <= o.max_abs_deviation_mm)) continue;
    const int row = static_cast<int>(std::floor((v.y() - map.height0_mm) / o.height_step_mm));
    if (row < 0 || row >= map.rows) continue;
    double a = std::atan2(v.z(), v.x()) * 180. / M_PI;
    if (a < 0.) a += 360.;
    const int col = std::min(map.cols - 1, static_cast<int>(a / o.angle_step_deg));
    sum[static_cast<std::size_t>(row) * map.cols + col] += mesh.deviation_mm[i];
    ++n[static_cast<std::size_t>(row) * map.cols + col];
  }
  map.deviation.assign(sum.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (n[k] >= o.min_samples) map.deviation[k] = static_cast<float>(sum[k] / n[k]);
  }
  // Poisson's vertices sit on octree cell planes, so some height bins catch none: a bin empty
  // between two filled ones above and below takes their mean.
  std::vector<float> filled = map.deviation;
  for (int r = 1; r + 1 < map.rows; ++r) {
    for (int c = 0; c < map.cols; ++c) {
      const float below = map.at(r - 1, c), above = map.at(r + 1, c);
      if (!std::isfinite(map.at(r, c)) && std::isfinite(below) && std::isfinite(above)) {
        filled[static_cast<std::size_t>(r) * map.cols + c] = 0.5f * (below + above);
      }
    }
  }
  map.deviation = std::move(filled);
  return map;
}

}  // namespace tubescope
