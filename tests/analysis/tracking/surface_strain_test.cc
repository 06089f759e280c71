// Strain from material points: on exact points of a tube, a radial expansion is pure hoop strain,
// an axial stretch pure axial strain and a twist a shear, at the closed-form Green-Lagrange
// values; a bulge's flank and its reading through subsets; the window grown where the noise is
// high; a point without enough neighbours has none.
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

// The tube of Tube() with an axisymmetric Gaussian bulge of `amplitude` (mm, radial) and
// standard deviation `width` (mm) at height `centre`, positions exact.
void BulgedTube(double amplitude, double width, double centre,
                std::vector<std::optional<Eigen::Vector3d>>& ref,
                std::vector<std::optional<Eigen::Vector3d>>& cur) {
  Tube(
      [&](double t, double h) {
        const double r = kR + amplitude * std::exp(-0.5 * std::pow((h - centre) / width, 2));
        return Eigen::Vector3d(r * std::cos(t), h, r * std::sin(t));
      },
      ref, cur);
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

// A bulge: the radial displacement a Gaussian along the height (2 mm, 30 mm standard
// deviation), so at its flank the field is strongly third-order. Hoop stretch (R + w) / R,
// axial stretch sqrt(1 + w'^2): the closed-form Green strains.
TEST(SurfaceStrain, TheThirdOrderPartLeavesABulgesFlank) {
  const double amplitude = 2., width = 30., centre = 200.;
  const auto w = [&](double h) {
    return amplitude * std::exp(-0.5 * (h - centre) * (h - centre) / (width * width));
  };
  const auto motion = [&](double t, double h) {
    const double r = kR + w(h);
    return Eigen::Vector3d(r * std::cos(t), h, r * std::sin(t));
  };
  std::vector<std::optional<Eigen::Vector3d>> ref, cur;
  Tube(motion, ref, cur);
  StrainOptions with, without;
  without.cubic_window_mm = 0.;
  const auto a = SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), with);
  const auto b =
      SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), without);
  // Over the bulge's generator at theta = 0, from 2.5 standard deviations below to above.
  double hoop_with = 0., hoop_without = 0., axial_with = 0., axial_without = 0., worst = 0.;
  int n = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double h = ref[i]->y();
    if (std::abs(ref[i]->z()) > 1e-9 || std::abs(h - centre) > 2.5 * width) continue;
    ASSERT_TRUE(a[i].ok && b[i].ok) << h;
    const double slope = -w(h) * (h - centre) / (width * width);
    const double hoop = 0.5 * (std::pow((kR + w(h)) / kR, 2) - 1.), axial = 0.5 * slope * slope;
    hoop_with += std::pow(a[i].e_hoop - hoop, 2);
    hoop_without += std::pow(b[i].e_hoop - hoop, 2);
    axial_with += std::pow(a[i].e_axial - axial, 2);
    axial_without += std::pow(b[i].e_axial - axial, 2);
    worst = std::max(worst, std::abs(a[i].e_hoop - hoop));
    ++n;
  }
  ASSERT_GT(n, 20);
  std::printf(
      "hoop RMS error %.1f (without %.1f), axial %.1f (%.1f), worst hoop %.1f microstrain\n",
      1e6 * std::sqrt(hoop_with / n), 1e6 * std::sqrt(hoop_without / n),
      1e6 * std::sqrt(axial_with / n), 1e6 * std::sqrt(axial_without / n), 1e6 * worst);
  // Measured: hoop 101 against 330, axial 23 against 65, worst hoop 198 (1 % of the peak).
  EXPECT_LT(hoop_with, 0.4 * 0.4 * hoop_without);
  EXPECT_LT(axial_with, 0.5 * 0.5 * axial_without);
  const double peak = 0.5 * (std::pow((kR + amplitude) / kR, 2) - 1.);
  EXPECT_LT(worst, 0.015 * peak);
}

// A bulge read through subsets: each point's radial displacement is the true one averaged over
// a 15 mm square footprint (what a first-order subset of 24 px at 1.6 px/mm reads), so the peak is
// under-read and the flanks over-read; the shifts put the points back near the truth.
TEST(SurfaceStrain, SubsetSmoothingIsUndoneAtABulge) {
  const double amplitude = 4., width = 30., centre = 200., side = 15., scale = 1.6;
  const auto w = [&](double h) {
    return amplitude * std::exp(-0.5 * (h - centre) * (h - centre) / (width * width));
  };
  const auto read = [&](double h) {  // the box average along the height (w is constant in theta)
    double sum = 0.;
    for (int k = 0; k < 301; ++k) sum += w(h - 0.5 * side + side * k / 300.);
    return sum / 301.;
  };
  std::vector<std::optional<Eigen::Vector3d>> ref, cur;
  Tube(
      [&](double t, double h) {
        const double r = kR + read(h);
        return Eigen::Vector3d(r * std::cos(t), h, r * std::sin(t));
      },
      ref, cur);
  std::vector<Eigen::Vector2d> px;
  for (const auto& X : ref)
    px.emplace_back(scale * kR * std::atan2(X->z(), X->x()), scale * X->y());
  const double variance = std::pow(side * scale, 2) / 12.;
  const auto shift = SubsetSmoothingShifts(ref, cur, Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d::UnitY(), px, variance, 30., {});
  double before = 0., after = 0.;
  int n = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double h = ref[i]->y();
    if (std::abs(ref[i]->z()) > 1e-9 || std::abs(h - centre) > 2.5 * width) continue;
    const Eigen::Vector3d radial = Eigen::Vector3d(ref[i]->x(), 0., ref[i]->z()).normalized();
    before += std::pow(read(h) - w(h), 2);
    after += std::pow((*cur[i] + shift[i] - *ref[i]).dot(radial) - w(h), 2);
    ++n;
  }
  ASSERT_GT(n, 20);
  std::printf("radial RMS error %.4f mm, %.4f mm read through the subsets\n", std::sqrt(after / n),
              std::sqrt(before / n));
  EXPECT_LT(after, 0.2 * 0.2 * before);
}

// Where a point's strain sigma is above the target its window grows: a noisy uniform stretch
// reads closer to the truth; over a bulge, the bias the wider window adds stays within the
// noise it removes.
TEST(SurfaceStrain, TheWindowGrowsWhereTheNoiseIsHigh) {
  const double e = 2e-3, noise = 0.01;
  std::uint32_t state = 12345u;
  const auto gauss = [&] {  // Box-Muller on a small LCG, reproducible
    const auto uniform = [&] {
      state = state * 1664525u + 1013904223u;
      return (state + 0.5) / 4294967296.;
    };
    return std::sqrt(-2. * std::log(uniform())) * std::cos(2. * M_PI * uniform());
  };
  std::vector<std::optional<Eigen::Vector3d>> ref, cur;
  Tube(
      [&](double t, double h) {
        const double r = (1. + e) * kR;
        const double nx = gauss(), ny = gauss(), nz = gauss();
        return Eigen::Vector3d(r * std::cos(t) + noise * nx, h + noise * ny,
                               r * std::sin(t) + noise * nz);
      },
      ref, cur);
  const std::vector<Eigen::Vector2d> sigma(ref.size(), Eigen::Vector2d(noise, noise));
  StrainOptions fixed, grown;
  fixed.sigma_target = 0.;
  grown.sigma_target = 1e-4;
  grown.max_window_mm = 32.;
  const auto a =
      SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), fixed, sigma);
  const auto b =
      SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), grown, sigma);
  const double truth = 0.5 * ((1. + e) * (1. + e) - 1.);
  double err_fixed = 0., err_grown = 0., window = 0.;
  int n = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (!a[i].ok || !b[i].ok) continue;
    err_fixed += std::pow(a[i].e_hoop - truth, 2);
    err_grown += std::pow(b[i].e_hoop - truth, 2);
    window += b[i].window_mm;
    ++n;
  }
  ASSERT_GT(n, 100);
  std::printf("hoop RMS error %.0f microstrain grown (mean window %.1f mm), %.0f at 20 mm\n",
              1e6 * std::sqrt(err_grown / n), window / n, 1e6 * std::sqrt(err_fixed / n));
  EXPECT_GT(window / n, 22.);
  EXPECT_LT(err_grown, 0.8 * 0.8 * err_fixed);

  // The bulge of TheThirdOrderPartLeavesABulgesFlank, exact, with the same sigmas.
  const double amplitude = 2., width = 30., centre = 200.;
  std::vector<std::optional<Eigen::Vector3d>> bref, bcur;
  BulgedTube(amplitude, width, centre, bref, bcur);
  const auto c =
      SurfaceStrains(bref, bcur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), grown, sigma);
  const auto d =
      SurfaceStrains(bref, bcur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), fixed, sigma);
  double bulge_grown = 0., bulge_fixed = 0., peak_window = 0., sigma_fixed = 0.;
  int m = 0;
  for (std::size_t i = 0; i < bref.size(); ++i) {
    const double h = bref[i]->y();
    if (std::abs(bref[i]->z()) > 1e-9 || std::abs(h - centre) > 2.5 * width) continue;
    ASSERT_TRUE(c[i].ok && d[i].ok) << h;
    const double r = kR + amplitude * std::exp(-0.5 * std::pow((h - centre) / width, 2));
    const double hoop = 0.5 * (std::pow(r / kR, 2) - 1.);
    bulge_grown += std::pow(c[i].e_hoop - hoop, 2);
    bulge_fixed += std::pow(d[i].e_hoop - hoop, 2);
    sigma_fixed += d[i].sigma_e_hoop * d[i].sigma_e_hoop;
    if (std::abs(h - centre) < 2.5) peak_window = c[i].window_mm;
    ++m;
  }
  std::printf(
      "bulge: hoop RMS error %.0f microstrain grown (window at the peak %.1f mm), %.0f at 20 mm "
      "(its sigma %.0f)\n",
      1e6 * std::sqrt(bulge_grown / m), peak_window, 1e6 * std::sqrt(bulge_fixed / m),
      1e6 * std::sqrt(sigma_fixed / m));
  // Measured: 198 against 101 (sigma 145): the bias a wider window adds stays within the noise
  // it was traded against (grow_consistency sigmas).
  EXPECT_LT(bulge_grown, std::pow(grown.grow_consistency, 2) * sigma_fixed);
}

// A displacement the window's polynomial cannot follow (a bulge narrower than the window) leaves
// residuals far above the points' stated noise: the strain's sigmas are widened by them (the
// strains themselves unchanged), and where the stated noise is the real one they stay as they
// were.
TEST(SurfaceStrain, SigmasWidenWhereTheFitCannotFollowTheDisplacement) {
  const double amplitude = 0.4, width = 6., centre = 200., noise = 0.002;
  std::vector<std::optional<Eigen::Vector3d>> ref, cur;
  BulgedTube(amplitude, width, centre, ref, cur);
  const std::vector<Eigen::Vector2d> sigma(ref.size(), Eigen::Vector2d(noise, noise));
  StrainOptions widened, stated;
  stated.widen_by_misfit = false;
  const auto a =
      SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), widened, sigma);
  const auto b =
      SurfaceStrains(ref, cur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), stated, sigma);
  double z_widened = 0., z_stated = 0.;
  int n = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double h = ref[i]->y();
    if (std::abs(ref[i]->z()) > 30. || std::abs(h - centre) > 3. * width) continue;
    ASSERT_TRUE(a[i].ok && b[i].ok) << h;
    EXPECT_EQ(a[i].e_hoop, b[i].e_hoop);
    EXPECT_EQ(a[i].window_mm, b[i].window_mm);
    const double r = kR + amplitude * std::exp(-0.5 * std::pow((h - centre) / width, 2));
    const double error = a[i].e_hoop - 0.5 * (std::pow(r / kR, 2) - 1.);
    z_widened += std::pow(error / a[i].sigma_e_hoop, 2);
    z_stated += std::pow(error / b[i].sigma_e_hoop, 2);
    EXPECT_GT(a[i].misfit_hoop, 1.);
    ++n;
  }
  ASSERT_GT(n, 50);
  z_widened = std::sqrt(z_widened / n), z_stated = std::sqrt(z_stated / n);
  std::printf("hoop z-score RMS at the bulge %.1f widened, %.1f from the stated noise\n", z_widened,
              z_stated);
  EXPECT_GT(z_stated, 5.) << "the stated noise alone does not cover a bulge the fit misses";
  EXPECT_LT(z_widened, 0.5 * z_stated);

  // Pure noise of the stated size: the residuals are the noise, so the sigmas hardly move.
  std::uint32_t state = 777u;
  const auto gauss = [&] {
    const auto uniform = [&] {
      state = state * 1664525u + 1013904223u;
      return (state + 0.5) / 4294967296.;
    };
    return std::sqrt(-2. * std::log(uniform())) * std::cos(2. * M_PI * uniform());
  };
  std::vector<std::optional<Eigen::Vector3d>> nref, ncur;
  const double stated_noise = 0.01;
  Tube(
      [&](double t, double h) {
        return Eigen::Vector3d(kR * std::cos(t) + stated_noise * gauss(),
                               h + stated_noise * gauss(),
                               kR * std::sin(t) + stated_noise * gauss());
      },
      nref, ncur);
  const std::vector<Eigen::Vector2d> nsigma(nref.size(),
                                            Eigen::Vector2d(stated_noise, stated_noise));
  const auto c = SurfaceStrains(nref, ncur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                                widened, nsigma);
  const auto d =
      SurfaceStrains(nref, ncur, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), stated, nsigma);
  double ratio = 0.;
  int m = 0;
  for (std::size_t i = 0; i < nref.size(); ++i) {
    if (!c[i].ok) continue;
    ratio += c[i].sigma_e_hoop / d[i].sigma_e_hoop;
    ++m;
  }
  ASSERT_GT(m, 100);
  EXPECT_LT(ratio / m, 1.15) << "mean widening where the stated noise is the real one";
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
