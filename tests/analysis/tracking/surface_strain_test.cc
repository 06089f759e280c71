// Strain from material points: on exact points of a tube, a radial expansion is pure hoop strain,
// an axial stretch pure axial strain and a twist a shear, at the closed-form Green-Lagrange
// values; a point without enough neighbours has none.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "analysis/tracking/surface_strain.h"

namespace tubescope {
namespace {

constexpr double kR = 100.;

// Material points on a tube about the y axis (theta from x towards +z, the direction of
// hoop = n x a with a = +y), 5 mm apart, and their positions after `motion`.
void Tube(const std::function<Eigen::Vector3d(double, double)>& motion,
          std::vector<std::optional<Eigen::Vector3d>>& ref,
          std::vector<std::optional<Eigen::Vector3d>>& cur) {
  for (double h = 100.; h <= 300.; h += 5.) {
    for (double s = -60.; s <= 60.; s += 5.) {  // arc length
      const double t = s / kR;
      ref.emplace_back(Eigen::Vector3d(kR * std::cos(t), h, kR * std::sin(t)));
      cur.emplace_back(motion(t, h));
    }
  }
}

PointStrain Middle(const std::function<Eigen::Vector3d(double, double)>& motion) {
  std::vector<std::optional<Eigen::Vector3d>> ref, cur;
  Tube(motion, ref, cur);
  const auto strains = SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if ((*ref[i] - Eigen::Vector3d(kR, 200., 0.)).norm() < 1e-9) return strains[i];
  }
  return {};
}

TEST(SurfaceStrain, ClosedFormsOnATube) {
  const double e = 2e-3;
  const PointStrain hoop = Middle([&](double t, double h) {
    return Eigen::Vector3d((1. + e) * kR * std::cos(t), h, (1. + e) * kR * std::sin(t));
  });
  ASSERT_TRUE(hoop.ok);
  EXPECT_NEAR(hoop.e_hoop, 0.5 * ((1. + e) * (1. + e) - 1.), 1e-7);
  EXPECT_NEAR(hoop.e_axial, 0., 1e-7);
  EXPECT_NEAR(hoop.e_shear, 0., 1e-7);

  const PointStrain axial = Middle([&](double t, double h) {
    return Eigen::Vector3d(kR * std::cos(t), (1. - e) * h + 7., kR * std::sin(t));
  });
  EXPECT_NEAR(axial.e_axial, 0.5 * ((1. - e) * (1. - e) - 1.), 1e-7);
  EXPECT_NEAR(axial.e_hoop, 0., 1e-7);
  EXPECT_NEAR(axial.e2, axial.e_axial, 1e-9);

  const double k = 1e-5;  // twist (rad / mm): engineering shear R k = 1e-3
  const PointStrain twist = Middle([&](double t, double h) {
    const double tt = t + k * h;
    return Eigen::Vector3d(kR * std::cos(tt), h, kR * std::sin(tt));
  });
  // Within 0.5 %: the fit's quadratic terms leave the hoop-varying tangent's third-order part
  // (<u^2> / 2 R^2 over the window).
  EXPECT_NEAR(twist.e_shear, 0.5 * kR * k, 0.005 * 0.5 * kR * k);
  EXPECT_NEAR(twist.e_hoop, 0., 1e-7);
  EXPECT_NEAR(twist.e_axial, 0.5 * kR * k * kR * k, 1e-7);
  EXPECT_NEAR(std::abs(twist.angle_rad), M_PI / 4, 1e-3);
}

TEST(SurfaceStrain, APointWithTooFewNeighboursHasNone) {
  std::vector<std::optional<Eigen::Vector3d>> ref{Eigen::Vector3d(kR, 0., 0.),
                                                  Eigen::Vector3d(kR, 5., 0.)};
  const auto s = SurfaceStrains(ref, ref, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  EXPECT_FALSE(s[0].ok);
  EXPECT_EQ(s[0].points, 2);
}

}  // namespace
}  // namespace tubescope
