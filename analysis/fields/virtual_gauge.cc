#include "analysis/fields/virtual_gauge.h"

#include <fmt/core.h>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "analysis/fields/instrument_spec.h"
#include "analysis/fields/surface_fit.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

// The mean engineering strain along the gauge of the followed points' own strains (their
// windows' fits) within its line and band, with the mean of their sigmas (their windows overlap,
// so their errors are not independent); none with fewer than 2 such points.
std::optional<std::pair<double, double>> MeanPointStrain(const GaugeSpec& g,
                                                         const FrameField& field, double R) {
  const bool hoop = g.direction == GaugeDirection::kHoop;
  double sum = 0., sigma = 0.;
  int n = 0;
  for (const FieldPoint& p : field.points) {
    SurfaceSample k;
    if (!p.has_strain() || !SampleAbout(p, g.height_mm, g.angle_deg, R, hoop, k)) continue;
    if (std::abs(k.along) > 0.5 * g.length_mm || std::abs(k.across) > kGaugeBandMm) continue;
    const double e = hoop ? p.e_hoop : p.e_axial;
    sum += std::sqrt(1. + 2. * e) - 1.;
    sigma += hoop ? p.sigma_e_hoop : p.sigma_e_axial;
    ++n;
  }
  if (n < 2 || !std::isfinite(sum) || !std::isfinite(sigma)) return std::nullopt;
  return std::pair{sum / n, sigma / n};
}

}  // namespace

GaugeSpec ParseGauge(const std::string& text) {
  const std::vector<std::string> parts =
      SplitInstrument("gauge", text, 5, "NAME:HEIGHT_MM:ANGLE_DEG:hoop|axial:LENGTH_MM");
  GaugeSpec g;
  g.name = parts[0];
  g.height_mm = InstrumentNumber("gauge", text, parts[1], "the height");
  g.angle_deg = InstrumentNumber("gauge", text, parts[2], "the angle");
  if (parts[3] == "hoop") {
    g.direction = GaugeDirection::kHoop;
  } else if (parts[3] == "axial") {
    g.direction = GaugeDirection::kAxial;
  } else {
    throw Error(fmt::format("gauge '{}': direction '{}' is not hoop or axial", text, parts[3]));
  }
  g.length_mm = InstrumentNumber("gauge", text, parts[4], "the length");
  if (g.length_mm <= 0.) {
    throw Error(fmt::format("gauge '{}': its length {} mm is not positive", text, parts[4]));
  }
  return g;
}

GaugeReading ReadGauge(const GaugeSpec& g, const FrameField& field) {
  GaugeReading out;
  const double R = MedianRadius(field);
  const bool hoop = g.direction == GaugeDirection::kHoop;
  std::vector<SurfaceSample> samples;
  int halves[2] = {0, 0};
  for (const FieldPoint& p : field.points) {
    SurfaceSample k;
    if (!SampleAbout(p, g.height_mm, g.angle_deg, R, hoop, k)) continue;
    if (std::abs(k.along) > 0.5 * g.length_mm || std::abs(k.across) > kGaugeBandMm) continue;
    samples.push_back(k);
    ++halves[k.along < 0. ? 0 : 1];
  }
  out.points = static_cast<int>(samples.size());
  if (samples.size() < 6) {
    out.reason = fmt::format("only {} followed points along its line (6 needed)", samples.size());
    return out;
  }
  if (halves[0] < 2 || halves[1] < 2) {
    out.reason = fmt::format("its line's {} half has {} followed points (2 needed)",
                             halves[0] < 2 ? "first" : "second", std::min(halves[0], halves[1]));
    return out;
  }
  const bool quadratic = samples.size() >= kQuadraticPoints;
  const double L = g.length_mm;
  const LineFit r = FitComponent(samples, 0, quadratic, L),
                t = FitComponent(samples, 1, quadratic, L),
                a = FitComponent(samples, 2, quadratic, L);
  // The line's unit tangent, deformed (cylindrical components), on average along the line.
  const Eigen::Vector3d stretched =
      hoop ? Eigen::Vector3d(1. + t.slope + r.mean / R, r.slope - t.mean / R, a.slope)
           : Eigen::Vector3d(1. + a.slope, r.slope, t.slope);
  out.strain = stretched.norm() - 1.;
  out.sigma = hoop ? std::sqrt(t.var_slope + r.var_mean / (R * R)) : std::sqrt(a.var_slope);
  // The points' own strains are far less noisy but read over their windows; kept where they
  // agree with the line's fit (a strain varying across the windows, a bulge, keeps the fit).
  if (const auto mean = MeanPointStrain(g, field, R);
      mean && std::abs(mean->first - *out.strain) <= kGaugeConsistency * out.sigma) {
    out.strain = mean->first;
    out.sigma = mean->second;
  }
  return out;
}

}  // namespace tubescope
