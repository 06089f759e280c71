// The bulge amplitude about the local (swayed) axis. A synthetic tube surface seen
// over 200° (as two stereo pairs see it), with millimetre-scale stereo noise absent but the
// geometry exact: a cantilever's sway (cubic in h), the frame's own fit's tilt and offset, and
// a Gaussian bulge (ring + lobe, as the simulator's). Sway and tilt alone must not read as a
// bulge; the bulge's amplitude, height and angle must come back; the onset needs two frames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/monitoring/local_bulge.h"

namespace tubescope {
namespace {

struct Surface {
  double radius = 101.5;
  double sway_top = 0., height = 1200.;  // cantilever: s(h) = top (h/H)^2 (3 - h/H) / 2
  double tilt = 0., offset_x = 0.;       // the frame's straight fit is off the local axis
  double bulge = 0., bulge_h = 110., bulge_sigma = 35., bulge_angle_deg = 110., ring = 0.6;
  double noise = 0.;
  double Radius(double theta, double h) const {
    const double g = std::exp(-0.5 * std::pow((h - bulge_h) / bulge_sigma, 2));
    return radius +
           bulge * g * (ring + (1. - ring) * std::cos(theta - bulge_angle_deg * M_PI / 180.));
  }
  TriangleMesh Mesh(unsigned seed = 1) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0., 1.);
    TriangleMesh m;
    for (double h = 0.; h <= 700.; h += 2.) {
      const double x = h / height;
      const double sway = sway_top * x * x * (3. - x) / 2. + tilt * h + offset_x;
      for (double a = -10.; a <= 190.; a += 1.2) {
        const double t = a * M_PI / 180., r = Radius(t, h) + noise * n(rng);
        m.vertices.emplace_back(static_cast<float>(sway + r * std::cos(t)), static_cast<float>(h),
                                static_cast<float>(r * std::sin(t)));
      }
    }
    return m;
  }
};

TEST(LocalBulge, SwayAndTiltAreNotABulge) {
  Surface s;
  s.noise = 0.05;
  const LocalBulge ref = MeasureLocalBulge(s.Mesh(1), std::nullopt);
  ASSERT_TRUE(ref.ok) << ref.message;
  s.sway_top = 30.;  // twice the simulator's largest
  s.tilt = -0.02;    // the straight fit leans against the sway
  s.offset_x = 1.5;
  const LocalBulge swayed = MeasureLocalBulge(s.Mesh(2), ref.profile);
  ASSERT_TRUE(swayed.ok) << swayed.message;
  std::printf("swayed: amplitude %.3f mm, median %.3f, noise %.3f\n", swayed.amplitude_mm,
              swayed.median_mm, swayed.noise_mm);
  EXPECT_LT(swayed.amplitude_mm, 0.1);  // noise 0.05 mm per vertex
}

TEST(LocalBulge, AmplitudeHeightAndAngleOfABulgeOnASwayedColumn) {
  Surface s;
  s.noise = 0.05;
  const LocalBulge ref = MeasureLocalBulge(s.Mesh(1), std::nullopt);
  ASSERT_TRUE(ref.ok);
  s.sway_top = 15.;
  s.tilt = 0.0125;
  s.bulge = 8.;
  const LocalBulge b = MeasureLocalBulge(s.Mesh(3), ref.profile);
  ASSERT_TRUE(b.ok) << b.message;
  std::printf("bulge: %.3f mm (window %.3f) at %.1f mm, %.1f deg; truth 8 mm at 110 mm, 110 deg\n",
              b.amplitude_mm, b.window_mm, b.height_mm, b.angle_deg);
  EXPECT_NEAR(b.amplitude_mm, 8., 0.1);
  EXPECT_LT(b.window_mm, b.amplitude_mm);  // the window's mean is below the peak
  EXPECT_NEAR(b.height_mm, 110., 3.);
  EXPECT_NEAR(b.angle_deg, 110., 6.);
  // Against the frame's own straight axis the lobe's side shift would be part of the sway:
  // the row centres in the bulge are left out of the local axis.
  EXPECT_GT(b.rows_used, 100);
}

TEST(LocalBulge, OnsetNeedsTwoFramesInARowBeyondTheBand) {
  Surface s;
  s.noise = 0.05;
  std::vector<LocalBulge> series{MeasureLocalBulge(s.Mesh(1), std::nullopt)};  // the reference
  ASSERT_TRUE(series[0].is_reference);
  std::vector<int> frames{100};
  const double amplitude[] = {0., 0., 2., 0., 1., 2., 3.};  // a blip at 103, onset at 105
  for (int f = 1; f < 8; ++f) {
    s.bulge = amplitude[f - 1];
    s.sway_top = f % 2 ? 10. : -10.;
    series.push_back(MeasureLocalBulge(s.Mesh(10 + f), series[0].profile));
    frames.push_back(100 + f);
  }
  // The baseline: frames 101 and 102 (after the reference), noise only.
  const BulgeBand band = FindBulgeBand(series, 2, 5.);
  ASSERT_EQ(band.baseline_frames, 2);
  std::printf("baseline %.3f mm, spread %.3f mm; upper edge at 103: %.3f mm\n", band.baseline_mm,
              band.spread_mm, band.Upper(series[3]));
  EXPECT_LT(band.baseline_mm, 0.1);
  EXPECT_FALSE(band.Beyond(series[0]));  // the reference never is
  EXPECT_TRUE(band.Beyond(series[3]));   // the blip is...
  EXPECT_FALSE(band.Beyond(series[4]));
  const auto onset = FindBulgeOnset(frames, series, band);
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->index, 5u);  // ...but the next frame does not confirm it; the growth does
  EXPECT_EQ(onset->frame, 105);
  // The last frame alone cannot be confirmed; a band needs 2 baseline frames.
  const std::vector<LocalBulge> short_series(series.begin(), series.begin() + 6);
  EXPECT_FALSE(FindBulgeOnset({100, 101, 102, 103, 104, 105}, short_series, band).has_value());
  EXPECT_EQ(FindBulgeBand({series[0], series[1]}, 2, 5.).baseline_frames, 0);
}

TEST(LocalBulge, TooLittleSurfaceIsSaid) {
  TriangleMesh m;
  m.vertices.emplace_back(100.f, 50.f, 0.f);
  const LocalBulge b = MeasureLocalBulge(m, std::nullopt);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.message.find("no vertices between the heights"), std::string::npos) << b.message;
}

}  // namespace
}  // namespace tubescope
