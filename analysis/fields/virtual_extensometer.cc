#include "analysis/fields/virtual_extensometer.h"

#include <fmt/core.h>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/fields/instrument_spec.h"
#include "analysis/fields/surface_fit.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr const char* kKind = "extensometer";

// The place of (height, angle) on the cylinder of radius R, and its radial and hoop directions.
struct SurfacePlace {
  Eigen::Vector3d at, radial, hoop;
};
SurfacePlace PlaceOf(double height_mm, double angle_deg, double R) {
  const double a = angle_deg * M_PI / 180.;
  const Eigen::Vector3d radial(std::cos(a), 0., std::sin(a));
  return {R * radial + height_mm * Eigen::Vector3d::UnitY(), radial,
          Eigen::Vector3d(-std::sin(a), 0., std::cos(a))};
}

// One end's displacement (specimen frame, mm) and its covariance, or the number of followed
// points around it where too few.
struct EndFit {
  int points = 0;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};
EndFit FitEnd(const FrameField& field, double height_mm, double angle_deg, double R) {
  std::vector<SurfaceSample> samples;
  for (const FieldPoint& p : field.points) {
    SurfaceSample k;
    if (!SampleAbout(p, height_mm, angle_deg, R, false, k)) continue;
    if (std::hypot(k.along, k.across) <= kExtensometerEndMm) samples.push_back(k);
  }
  EndFit out;
  out.points = static_cast<int>(samples.size());
  if (samples.size() < 4) return out;
  const FitTerms terms =
      samples.size() >= kQuadraticPoints ? FitTerms::kQuadratic : FitTerms::kLinear;
  const SurfacePlace place = PlaceOf(height_mm, angle_deg, R);
  const Eigen::Vector3d dirs[3] = {place.radial, place.hoop, Eigen::Vector3d::UnitY()};
  for (int c = 0; c < 3; ++c) {
    const LineFit f = FitComponent(samples, c, terms, 0.);
    out.u += f.mean * dirs[c];
    out.cov += f.var_mean * dirs[c] * dirs[c].transpose();
  }
  return out;
}

}  // namespace

ExtensometerSpec ParseExtensometer(const std::string& text) {
  const std::vector<std::string> parts =
      SplitInstrument(kKind, text, 5, "NAME:HEIGHT1_MM:ANGLE1_DEG:HEIGHT2_MM:ANGLE2_DEG");
  ExtensometerSpec e;
  e.name = parts[0];
  e.height1_mm = InstrumentNumber(kKind, text, parts[1], "the first height");
  e.angle1_deg = InstrumentNumber(kKind, text, parts[2], "the first angle");
  e.height2_mm = InstrumentNumber(kKind, text, parts[3], "the second height");
  e.angle2_deg = InstrumentNumber(kKind, text, parts[4], "the second angle");
  const double turn = std::remainder(e.angle2_deg - e.angle1_deg, 360.);
  if (std::abs(e.height2_mm - e.height1_mm) < 1. && std::abs(turn) < 1e-3) {
    throw Error(fmt::format("{} '{}': its two ends are the same point", kKind, text));
  }
  return e;
}

ExtensometerReading ReadExtensometer(const ExtensometerSpec& e, const FrameField& field) {
  ExtensometerReading out;
  const double R = MedianRadius(field);
  const Eigen::Vector3d X1 = PlaceOf(e.height1_mm, e.angle1_deg, R).at,
                        X2 = PlaceOf(e.height2_mm, e.angle2_deg, R).at;
  out.length_mm = (X2 - X1).norm();
  const EndFit a = FitEnd(field, e.height1_mm, e.angle1_deg, R),
               b = FitEnd(field, e.height2_mm, e.angle2_deg, R);
  out.points = std::min(a.points, b.points);
  if (a.points < 4 || b.points < 4) {
    const bool first = a.points < 4;
    out.reason = fmt::format(
        "its {} end ({:g} mm, {:g} deg) has only {} followed points within "
        "{:g} mm (4 needed)",
        first ? "first" : "second", first ? e.height1_mm : e.height2_mm,
        first ? e.angle1_deg : e.angle2_deg, first ? a.points : b.points, kExtensometerEndMm);
    return out;
  }
  const Eigen::Vector3d now = (X2 + b.u) - (X1 + a.u);
  out.change_mm = now.norm() - out.length_mm;
  const Eigen::Vector3d d = now.normalized();
  out.sigma_mm = std::sqrt(d.dot((a.cov + b.cov) * d));
  return out;
}

}  // namespace tubescope
