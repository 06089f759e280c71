#include "analysis/fields/virtual_gauge.h"

#include <fmt/core.h>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/util/error.h"

namespace tubescope {
namespace {

double Number(const std::string& text, const std::string& part, const char* what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(part, &used);
    if (used == part.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw Error(fmt::format("gauge '{}': {} '{}' is not a number", text, what, part));
}

// The tube's radius at the reference: the median distance of the points from the axis.
double MedianRadius(const FrameField& field) {
  std::vector<double> r;
  for (const FieldPoint& p : field.points) {
    if (std::isfinite(p.x_ref) && std::isfinite(p.z_ref)) r.push_back(std::hypot(p.x_ref, p.z_ref));
  }
  if (r.empty()) return 0.;
  const auto mid = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), mid, r.end());
  return *mid;
}

// From this many points on the displacement is fitted to second order (a bulge's curvature
// across and along the line stays out of the mean and the slope).
constexpr std::size_t kQuadraticPoints = 10;

struct Sample {
  double along = 0., across = 0.;
  std::array<double, 3> u{}, sigma{};  // radial, tangential, axial (mm)
};

// u = a + b along + c across (+ d along^2 + e across^2 + f along across where `quadratic`),
// weighted by 1 / sigma^2: the mean of u along the line (a + d L^2 / 12), its mean slope (b),
// and their variances.
struct LineFit {
  double mean = 0., slope = 0., var_mean = 0., var_slope = 0.;
};
LineFit FitComponent(const std::vector<Sample>& s, int c, bool quadratic, double L) {
  const int m = quadratic ? 6 : 3;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  for (const Sample& k : s) {
    const double sd = std::max(k.sigma[static_cast<std::size_t>(c)], 1e-4);
    const double w = 1. / (sd * sd);
    Eigen::VectorXd row(m);
    row.head<3>() << 1., k.along, k.across;
    if (quadratic) row.tail<3>() << k.along * k.along, k.across * k.across, k.along * k.across;
    N += w * row * row.transpose();
    y += w * row * k.u[static_cast<std::size_t>(c)];
  }
  const Eigen::MatrixXd cov = N.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::VectorXd x = cov * y;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);  // the mean along the line, as a row
  mean[0] = 1.;
  if (quadratic) mean[3] = L * L / 12.;
  return {mean.dot(x), x[1], mean.dot(cov * mean), cov(1, 1)};
}

}  // namespace

GaugeSpec ParseGauge(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
  if (parts.size() != 5 || parts[0].empty()) {
    throw Error(
        fmt::format("gauge '{}': expected NAME:HEIGHT_MM:ANGLE_DEG:hoop|axial:LENGTH_MM", text));
  }
  GaugeSpec g;
  g.name = parts[0];
  if (g.name.find_first_of(", \t\"") != std::string::npos) {
    throw Error(fmt::format("gauge '{}': its name may not hold commas, spaces or quotes", text));
  }
  g.height_mm = Number(text, parts[1], "the height");
  g.angle_deg = Number(text, parts[2], "the angle");
  if (parts[3] == "hoop") {
    g.direction = GaugeDirection::kHoop;
  } else if (parts[3] == "axial") {
    g.direction = GaugeDirection::kAxial;
  } else {
    throw Error(fmt::format("gauge '{}': direction '{}' is not hoop or axial", text, parts[3]));
  }
  g.length_mm = Number(text, parts[4], "the length");
  if (g.length_mm <= 0.) {
    throw Error(fmt::format("gauge '{}': its length {} mm is not positive", text, parts[4]));
  }
  return g;
}

GaugeReading ReadGauge(const GaugeSpec& g, const FrameField& field) {
  GaugeReading out;
  const double R = MedianRadius(field);
  const bool hoop = g.direction == GaugeDirection::kHoop;
  std::vector<Sample> samples;
  int halves[2] = {0, 0};
  for (const FieldPoint& p : field.points) {
    if (!p.followed() || !std::isfinite(p.u_radial_mm) || !std::isfinite(p.angle_deg)) continue;
    const double turn = std::remainder(p.angle_deg - g.angle_deg, 360.) * M_PI / 180.;
    const double s = R * turn, h = p.y_ref - g.height_mm;
    Sample k;
    k.along = hoop ? s : h;
    k.across = hoop ? h : s;
    if (std::abs(k.along) > 0.5 * g.length_mm || std::abs(k.across) > kGaugeBandMm) continue;
    k.u = {p.u_radial_mm, p.u_tangential_mm, p.u_axial_mm};
    k.sigma = {p.sigma_u_radial_mm, p.sigma_u_tangential_mm, p.sigma_u_axial_mm};
    for (double& sd : k.sigma) sd = std::isfinite(sd) ? sd : 0.;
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
  return out;
}

}  // namespace tubescope
