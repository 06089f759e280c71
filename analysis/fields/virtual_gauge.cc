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

// Whether the samples lie at three levels across the line (below a third of the band, within
// it, above it), two at least at each: a second order across is then determined.
bool SpansAcross(const std::vector<SurfaceSample>& s) {
  int levels[3] = {0, 0, 0};
  for (const SurfaceSample& k : s) {
    ++levels[k.across < -kGaugeBandMm / 3. ? 0 : k.across > kGaugeBandMm / 3. ? 2 : 1];
  }
  return levels[0] >= 2 && levels[1] >= 2 && levels[2] >= 2;
}

// The engineering strain along the gauge's line of the followed points' own strains (their
// windows' fits) within its length and band: fitted across the band where they lie in three rows
// (a strain varying across the line read at the line), else their mean; with the mean of their
// sigmas (their windows overlap, so their errors are not independent); none with fewer than 2.
std::optional<std::pair<double, double>> MeanPointStrain(const GaugeSpec& g,
                                                         const FrameField& field, double R) {
  const bool hoop = g.direction == GaugeDirection::kHoop;
  double sum = 0., sigma = 0.;
  std::vector<SurfaceSample> strains;
  for (const FieldPoint& p : field.points) {
    SurfaceSample k;
    if (!p.has_strain() || !SampleAbout(p, g.height_mm, g.angle_deg, R, hoop, k)) continue;
    if (std::abs(k.along) > 0.5 * g.length_mm || std::abs(k.across) > kGaugeBandMm) continue;
    const double e = hoop ? p.e_hoop : p.e_axial;
    const double sd = hoop ? p.sigma_e_hoop : p.sigma_e_axial;
    k.u[0] = 1e6 * (std::sqrt(1. + 2. * e) - 1.);  // microstrain: FitComponent's weights
    k.sigma[0] = 1e6 * sd;
    sum += k.u[0];
    sigma += sd;
    strains.push_back(k);
  }
  const int n = static_cast<int>(strains.size());
  if (n < 2 || !std::isfinite(sum) || !std::isfinite(sigma)) return std::nullopt;
  if (!SpansAcross(strains)) return std::pair{1e-6 * sum / n, sigma / n};
  const FitTerms terms =
      strains.size() >= kQuadraticPoints ? FitTerms::kQuadratic : FitTerms::kAcrossQuadratic;
  const LineFit fit = FitComponent(strains, 0, terms, g.length_mm);
  return std::pair{1e-6 * fit.mean, sigma / n};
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
  const FitTerms terms = samples.size() >= kQuadraticPoints ? FitTerms::kQuadratic
                         : SpansAcross(samples)              ? FitTerms::kAcrossQuadratic
                                                             : FitTerms::kLinear;
  const double L = g.length_mm;
  const LineFit r = FitComponent(samples, 0, terms, L), t = FitComponent(samples, 1, terms, L),
                a = FitComponent(samples, 2, terms, L);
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
