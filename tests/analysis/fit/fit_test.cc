// The circle and cylinder fits on synthetic points with exact answers: robust to outliers and
// partial arcs, and the sigma weights' effect on the estimates and their variance.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/fit/circle_fit.h"
#include "analysis/fit/cylinder_fit.h"
#include "analysis/fit/sigma_weights.h"

namespace tubescope {
namespace {

TEST(CircleFit, RobustToOutliersAndPartialArcs) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0., 0.3);
  std::uniform_real_distribution<double> u(0., 1.);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 3000; ++i) {
    const double t = -0.3 + 3.6 * u(rng);  // ~206 degrees of arc
    const double r = 101.5 + noise(rng) + (i % 20 == 0 ? 5. + 10. * u(rng) : 0.);  // 5% streaks
    pts.emplace_back(12. + r * std::cos(t), -7. + r * std::sin(t));
  }
  const CircleFit f = FitCircle(pts);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_NEAR(f.radius_mm, 101.5, 0.05);
  EXPECT_NEAR(f.centre.x(), 12., 0.05);
  EXPECT_NEAR(f.centre.y(), -7., 0.05);
  EXPECT_NEAR(f.rms_mm, 0.3, 0.05);
  EXPECT_FALSE(FitCircle({{0., 0.}, {1., 1.}}).ok);
}

// The fit weights (sigma_weights.h): with unequal point noise, weighing each point by
// median sigma / sigma shrinks the radius' spread, and the fit's variance formula (rms_mm^2 x
// radius_variance_factor, what the fit's sigma uses) still predicts the spread it has.
TEST(CircleFit, SigmaWeightsShrinkTheRadiusSpreadAndItsVarianceStaysHonest) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0., 1.);
  std::normal_distribution<double> unit(0., 1.);
  const int trials = 300;
  double sum[2] = {0., 0.}, sum2[2] = {0., 0.}, predicted[2] = {0., 0.};
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector2d> pts;
    std::vector<float> sigma;
    for (int i = 0; i < 400; ++i) {
      const double a = -0.2 + 3.5 * u(rng);         // ~200 degrees of arc
      const double s = u(rng) < 0.5 ? 0.04 : 0.25;  // half the points six times worse
      const double r = 101.5 + s * unit(rng);
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
      sigma.push_back(static_cast<float>(s));
    }
    const std::vector<double> w = SigmaWeights(sigma);
    CircleFitOptions o;
    o.huber_mm = 0.;  // the variance formula is least squares'
    o.trim_rounds = 0;
    for (int k = 0; k < 2; ++k) {
      const CircleFit f =
          FitCircle(pts, o, k == 1 ? std::span<const double>(w) : std::span<const double>());
      ASSERT_TRUE(f.ok) << f.message;
      sum[k] += f.radius_mm;
      sum2[k] += f.radius_mm * f.radius_mm;
      predicted[k] += f.rms_mm * f.rms_mm * f.radius_variance_factor;
    }
  }
  double sd[2], predicted_sd[2];
  for (int k = 0; k < 2; ++k) {
    const double mean = sum[k] / trials;
    sd[k] = std::sqrt(sum2[k] / trials - mean * mean);
    predicted_sd[k] = std::sqrt(predicted[k] / trials);
    std::printf("%s: radius sd %.4f mm, predicted %.4f mm, mean error %+.4f mm\n",
                k ? "weighted" : "unweighted", sd[k], predicted_sd[k], mean - 101.5);
    EXPECT_NEAR(sd[k] / predicted_sd[k], 1., 0.15) << k;
    EXPECT_NEAR(mean, 101.5, 4. * sd[k] / std::sqrt(trials)) << k;
  }
  EXPECT_LT(sd[1], 0.6 * sd[0]);
  // Equal sigmas weigh every point 1: the unweighted fit.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 100; ++i) {
    const double a = 0.05 * i;
    pts.emplace_back((50. + 0.1 * unit(rng)) * std::cos(a), (50. + 0.1 * unit(rng)) * std::sin(a));
  }
  const std::vector<double> ones = SigmaWeights(std::vector<float>(pts.size(), 0.2f));
  const CircleFit a = FitCircle(pts), b = FitCircle(pts, {}, ones);
  EXPECT_NEAR(a.radius_mm, b.radius_mm, 1e-9);
  EXPECT_NEAR(a.radius_variance_factor, b.radius_variance_factor, 1e-12);
}

// A third of the tube's surface biased 0.3 mm outwards and saying so (10x the sigma): the
// weighted cylinder fit leans on the rest.
TEST(CylinderFit, SigmaWeightsDiscountPointsThatSayTheyArePoor) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0., 1.);
  std::normal_distribution<double> noise(0., 0.03);
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> sigma;
  for (int i = 0; i < 20000; ++i) {
    const double a = 2. * M_PI * u(rng), y = 600. * u(rng);
    const bool poor = a < 2. * M_PI / 3.;
    const double r = 101.5 + noise(rng) + (poor ? 0.3 : 0.);
    pts.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(y),
                     static_cast<float>(r * std::sin(a)));
    sigma.push_back(poor ? 0.2f : 0.02f);
  }
  const CylinderPrior up{.prefer_direction = Eigen::Vector3d::UnitY()};
  const CylinderFit plain = FitCylinder(pts, {}, {}, up),
                    weighted = FitCylinder(pts, {}, sigma, up);
  ASSERT_TRUE(plain.ok && weighted.ok) << plain.message << weighted.message;
  const auto offset = [](const CylinderFit& f) {
    return Eigen::Vector2d(f.point.x(), f.point.z()).norm();
  };
  std::printf("radius error %+.4f -> %+.4f mm, axis offset %.4f -> %.4f mm\n",
              plain.radius_mm - 101.5, weighted.radius_mm - 101.5, offset(plain), offset(weighted));
  EXPECT_GT(std::abs(plain.radius_mm - 101.5) + offset(plain), 0.1);
  EXPECT_LT(std::abs(weighted.radius_mm - 101.5), 0.01);
  EXPECT_LT(offset(weighted), 0.01);
  EXPECT_NEAR(weighted.axis.dot(Eigen::Vector3d::UnitY()), 1., 1e-6);
}

}  // namespace
}  // namespace tubescope
