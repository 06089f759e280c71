#include "reports/mesh_values.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace tubescope {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The field's value of point p for the quantity (NaN: none).
double PointValue(const FieldPoint& p, MeshQuantity q) {
  switch (q) {
    case MeshQuantity::kHoopStrain:
      return 1e6 * p.e_hoop;
    case MeshQuantity::kAxialStrain:
      return 1e6 * p.e_axial;
    case MeshQuantity::kDisplacement:
      return p.u_radial_mm;
    case MeshQuantity::kDeviation:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// The followed points with a value, bucketed in cubes of `cell` mm.
struct PointGrid {
  double cell = 10.;
  struct Entry {
    Eigen::Vector3d position;
    double value;
  };
  std::unordered_map<long long, std::vector<Entry>> cells;

  static long long Key(long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  }
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return (p / cell).array().floor().cast<int>();
  }
  void Add(const Eigen::Vector3d& p, double v) {
    const Eigen::Vector3i c = Cell(p);
    cells[Key(c.x(), c.y(), c.z())].push_back({p, v});
  }
  // Gaussian-weighted mean (sigma = radius / 2) of the entries within `radius` of p.
  float Mean(const Eigen::Vector3d& p, double radius) const {
    const Eigen::Vector3i c = Cell(p);
    const double s2 = 2. * (0.5 * radius) * (0.5 * radius);
    double sw = 0., sv = 0.;
    for (int i = -1; i <= 1; ++i) {
      for (int j = -1; j <= 1; ++j) {
        for (int k = -1; k <= 1; ++k) {
          const auto it = cells.find(Key(c.x() + i, c.y() + j, c.z() + k));
          if (it == cells.end()) continue;
          for (const Entry& e : it->second) {
            const double d2 = (e.position - p).squaredNorm();
            if (d2 > radius * radius) continue;
            const double w = std::exp(-d2 / s2);
            sw += w;
            sv += w * e.value;
          }
        }
      }
    }
    return sw > 0. ? static_cast<float>(sv / sw) : kNaN;
  }
};

double Percentile99(const std::vector<float>& values, double floor) {
  std::vector<float> a;
  for (float v : values) {
    if (std::isfinite(v)) a.push_back(std::abs(v));
  }
  if (a.empty()) return floor;
  const auto k = a.size() * 99 / 100;
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
  return std::max(floor, static_cast<double>(a[k]));
}

}  // namespace

std::string ToString(MeshQuantity q) {
  switch (q) {
    case MeshQuantity::kDeviation:
      return "deviation";
    case MeshQuantity::kHoopStrain:
      return "hoop";
    case MeshQuantity::kAxialStrain:
      return "axial";
    case MeshQuantity::kDisplacement:
      return "displacement";
  }
  return "?";
}

std::string Describe(MeshQuantity q) {
  switch (q) {
    case MeshQuantity::kDeviation:
      return "radial deviation";
    case MeshQuantity::kHoopStrain:
      return "hoop strain";
    case MeshQuantity::kAxialStrain:
      return "axial strain";
    case MeshQuantity::kDisplacement:
      return "radial displacement";
  }
  return "?";
}

const std::vector<MeshQuantity>& MeshQuantities() {
  static const std::vector<MeshQuantity> all = {MeshQuantity::kDeviation, MeshQuantity::kHoopStrain,
                                                MeshQuantity::kAxialStrain,
                                                MeshQuantity::kDisplacement};
  return all;
}

std::optional<MeshQuantity> ParseMeshQuantity(const std::string& name) {
  for (MeshQuantity q : MeshQuantities()) {
    if (ToString(q) == name) return q;
  }
  return std::nullopt;
}

MeshValues ValuesOnMesh(const TriangleMesh& mesh, MeshQuantity quantity, const FrameField* field,
                        double range, double radius_mm) {
  MeshValues out;
  out.quantity = quantity;
  const bool strain = quantity == MeshQuantity::kHoopStrain || quantity == MeshQuantity::kAxialStrain;
  out.unit = strain ? "microstrain" : "mm";
  out.format = strain ? "%+.0f" : "%+.2f";
  if (quantity == MeshQuantity::kDeviation) {
    out.values = mesh.deviation_mm;
  } else {
    out.values.assign(mesh.vertices.size(), kNaN);
    if (field) {
      PointGrid grid;
      grid.cell = radius_mm;
      for (const FieldPoint& p : field->points) {
        const double v = PointValue(p, quantity);
        if (p.followed() && std::isfinite(v)) grid.Add({p.x, p.y, p.z}, v);
      }
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        out.values[i] = grid.Mean(mesh.vertices[i].cast<double>(), radius_mm);
      }
    }
  }
  for (float v : out.values) out.measured += std::isfinite(v) ? 1 : 0;
  out.range = range > 0. ? range : Percentile99(out.values, strain ? 100. : 0.1);
  return out;
}

}  // namespace tubescope
