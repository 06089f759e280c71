#include "analysis/fields/surface_fit.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace tubescope {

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

bool SampleAbout(const FieldPoint& p, double height_mm, double angle_deg, double R, bool hoop,
                 SurfaceSample& out) {
  if (!p.followed() || !std::isfinite(p.u_radial_mm) || !std::isfinite(p.angle_deg)) return false;
  const double turn = std::remainder(p.angle_deg - angle_deg, 360.) * M_PI / 180.;
  const double s = R * turn, h = p.y_ref - height_mm;
  out.along = hoop ? s : h;
  out.across = hoop ? h : s;
  out.u = {p.u_radial_mm, p.u_tangential_mm, p.u_axial_mm};
  out.sigma = {p.sigma_u_radial_mm, p.sigma_u_tangential_mm, p.sigma_u_axial_mm};
  for (double& sd : out.sigma) sd = std::isfinite(sd) ? sd : 0.;
  return true;
}

LineFit FitComponent(const std::vector<SurfaceSample>& s, int c, FitTerms terms, double L) {
  const int m = terms == FitTerms::kQuadratic ? 6 : terms == FitTerms::kAcrossQuadratic ? 4 : 3;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
  for (const SurfaceSample& k : s) {
    const double sd = std::max(k.sigma[static_cast<std::size_t>(c)], 1e-4);
    const double w = 1. / (sd * sd);
    Eigen::VectorXd row(m);
    row.head<3>() << 1., k.along, k.across;
    if (terms == FitTerms::kAcrossQuadratic) row[3] = k.across * k.across;
    if (terms == FitTerms::kQuadratic) {
      row.tail<3>() << k.along * k.along, k.across * k.across, k.along * k.across;
    }
    N += w * row * row.transpose();
    y += w * row * k.u[static_cast<std::size_t>(c)];
  }
  const Eigen::MatrixXd cov = N.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::VectorXd x = cov * y;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);  // the mean along the line, as a row
  mean[0] = 1.;
  if (terms == FitTerms::kQuadratic) mean[3] = L * L / 12.;
  return {mean.dot(x), x[1], mean.dot(cov * mean), cov(1, 1)};
}

}  // namespace tubescope
