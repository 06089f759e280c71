#include "registration/solid_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

int Steps(double length, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing)));
}

// A grid of points on the rectangle centre + s*u + t*v, |s| <= a/2, |t| <= b/2.
void Rectangle(const Eigen::Vector3d& centre, const Eigen::Vector3d& u, double a,
               const Eigen::Vector3d& v, double b, double spacing, Cloud* out) {
  const int na = Steps(a, spacing), nb = Steps(b, spacing);
  for (int i = 0; i <= na; ++i) {
    for (int j = 0; j <= nb; ++j) {
      const Eigen::Vector3d p = centre + (a * (static_cast<double>(i) / na - 0.5)) * u +
                                (b * (static_cast<double>(j) / nb - 0.5)) * v;
      out->push_back(p.cast<float>());
    }
  }
}

}  // namespace

Solid ParseSolid(const std::string& s) {
  const auto colon = s.find(':');
  std::vector<double> v;
  if (colon != std::string::npos) {
    std::stringstream in(s.substr(colon + 1));
    std::string item;
    while (std::getline(in, item, ',')) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(item, &used));
        if (used != item.size()) v.push_back(-1.);
      } catch (const std::exception&) {
        v.push_back(-1.);
      }
    }
  }
  const std::string kind = s.substr(0, colon);
  const bool positive = std::all_of(v.begin(), v.end(), [](double x) { return x > 0.; });
  Solid out;
  if (kind == "box" && v.size() == 3 && positive) {
    out.kind = Solid::Kind::kBox;
    out.box_size_mm = {v[0], v[1], v[2]};
    return out;
  }
  if (kind == "cylinder" && v.size() == 2 && positive) {
    out.kind = Solid::Kind::kCylinder;
    out.diameter_mm = v[0];
    out.height_mm = v[1];
    return out;
  }
  throw Error("solid '" + s + "': expected box:X,Y,Z or cylinder:D,H (mm, positive)");
}

std::string ToString(const Solid& s) {
  if (s.kind == Solid::Kind::kBox) {
    return fmt::format("box {:g} x {:g} x {:g} mm", s.box_size_mm.x(), s.box_size_mm.y(),
                       s.box_size_mm.z());
  }
  return fmt::format("cylinder D {:g} x H {:g} mm", s.diameter_mm, s.height_mm);
}

Cloud SampleSolid(const Solid& s, double spacing) {
  if (!(spacing > 0.)) throw Error("SampleSolid: spacing must be positive");
  Cloud out;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  if (s.kind == Solid::Kind::kBox) {
    const Eigen::Vector3d h = s.box_size_mm / 2.;
    for (double sign : {-1., 1.}) {
      Rectangle(sign * h.x() * X, Y, s.box_size_mm.y(), Z, s.box_size_mm.z(), spacing, &out);
      Rectangle(sign * h.y() * Y, X, s.box_size_mm.x(), Z, s.box_size_mm.z(), spacing, &out);
      Rectangle(sign * h.z() * Z, X, s.box_size_mm.x(), Y, s.box_size_mm.y(), spacing, &out);
    }
    return out;
  }
  const double r = s.diameter_mm / 2., h = s.height_mm / 2.;
  const int around = Steps(2. * M_PI * r, spacing), along = Steps(s.height_mm, spacing);
  for (int i = 0; i <= along; ++i) {
    const double y = -h + s.height_mm * i / along;
    for (int k = 0; k < around; ++k) {
      const double a = 2. * M_PI * k / around;
      out.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(y),
                       static_cast<float>(r * std::sin(a)));
    }
  }
  for (double y : {-h, h}) {
    for (int ring = 1; ring < Steps(r, spacing); ++ring) {
      const double rr = r * ring / Steps(r, spacing);
      const int n = Steps(2. * M_PI * rr, spacing);
      for (int k = 0; k < n; ++k) {
        const double a = 2. * M_PI * k / n;
        out.emplace_back(static_cast<float>(rr * std::cos(a)), static_cast<float>(y),
                         static_cast<float>(rr * std::sin(a)));
      }
    }
    out.emplace_back(0.f, static_cast<float>(y), 0.f);
  }
  return out;
}

double SurfaceDistance(const Solid& s, const Eigen::Vector3d& p) {
  if (s.kind == Solid::Kind::kBox) {
    const Eigen::Vector3d q = p.cwiseAbs() - s.box_size_mm / 2.;  // > 0 outside along an axis
    const double outside = q.cwiseMax(0.).norm();
    return outside > 0. ? outside : -q.maxCoeff();
  }
  const double r = std::hypot(p.x(), p.z()), R = s.diameter_mm / 2., H = s.height_mm / 2.;
  const double dr = r - R, dy = std::abs(p.y()) - H;
  if (dr <= 0. && dy <= 0.) return std::min(-dr, -dy);
  return std::hypot(std::max(dr, 0.), std::max(dy, 0.));
}

SolidEvaluation EvaluateAgainstSolid(const Cloud& model, const Solid& solid,
                                     const Eigen::Isometry3d& initial, bool align) {
  if (model.empty()) throw Error("model evaluation: the model has no points");
  SolidEvaluation ev;
  ev.T_solid_model = initial;
  if (align) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : Transformed(model, initial)) c += p.cast<double>();
    c /= static_cast<double>(model.size());
    Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
    centre.translation() = -c;
    const double size = solid.kind == Solid::Kind::kBox
                            ? solid.box_size_mm.minCoeff()
                            : std::min(solid.diameter_mm, solid.height_mm);
    IcpOptions o;
    o.flavour = IcpFlavour::kPointToPlane;
    o.max_correspondence_mm = size / 4.;
    o.max_iterations = 100;
    o.transformation_epsilon = 1e-12;
    const Cloud surface = SampleSolid(solid, std::max(0.5, size / 100.));
    ev.T_solid_model = AlignIcp(model, surface, centre * initial, o).T_design_scan;
  }
  double sum = 0.;
  for (const Eigen::Vector3f& p : Transformed(model, ev.T_solid_model)) {
    const double d = SurfaceDistance(solid, p.cast<double>());
    sum += d * d;
    ev.mean_mm += d;
    ev.max_mm = std::max(ev.max_mm, d);
  }
  ev.points = model.size();
  ev.rmse_mm = std::sqrt(sum / static_cast<double>(model.size()));
  ev.mean_mm /= static_cast<double>(model.size());
  return ev;
}

}  // namespace tubescope
