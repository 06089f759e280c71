// The noise floor of stationary frames: the spread of each component about its frame's mean,
// pooled over points and frames (a rigid offset of a whole frame is not noise), per pair, with
// the strain recomputed from the same points at fixed windows falling as the window grows.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <random>

#include "analysis/fields/noise_floor.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr double kRadius = 100.;

// A grid on the tube every 5 mm of arc and height: pair 0 over 10-80 degrees, pair 1 over
// 100-170 (no overlap).
FrameField Reference() {
  FrameField f;
  int id = 0;
  for (int pair = 0; pair < 2; ++pair) {
    const double from = pair == 0 ? 10. : 100.;
    for (double arc = 0.; arc <= 70. * M_PI / 180. * kRadius; arc += 5.) {
      for (double h = 0.; h <= 200.; h += 5.) {
        FieldPoint p;
        p.id = id++;
        p.pair = pair;
        p.angle_deg = from + arc / kRadius * 180. / M_PI;
        const double t = p.angle_deg * M_PI / 180.;
        p.x_ref = kRadius * std::cos(t), p.y_ref = h, p.z_ref = kRadius * std::sin(t);
        p.x = p.x_ref, p.y = p.y_ref, p.z = p.z_ref;
        p.u_radial_mm = p.u_tangential_mm = p.u_axial_mm = 0.;
        p.e_hoop = p.e_axial = p.e_shear = 0.;
        p.strain_window_mm = 20.;
        f.points.push_back(p);
      }
    }
  }
  return f;
}

// A stationary frame: each point displaced by noise of (0.01, 0.005, 0.003) mm radial /
// tangential / axial plus the frame's own rigid tangential offset; stored strains of spread
// 1e-4.
FrameField Stationary(const FrameField& ref, int frame, std::mt19937& rng) {
  std::normal_distribution<double> n;
  FrameField f = ref;
  f.frame = frame;
  const double offset = 0.05 * frame;
  for (FieldPoint& p : f.points) {
    const double t = p.angle_deg * M_PI / 180.;
    const Eigen::Vector3d radial(std::cos(t), 0., std::sin(t)), hoop(-std::sin(t), 0., std::cos(t));
    p.u_radial_mm = 0.01 * n(rng);
    p.u_tangential_mm = 0.005 * n(rng) + offset;
    p.u_axial_mm = 0.003 * n(rng);
    const Eigen::Vector3d x = Eigen::Vector3d(p.x_ref, p.y_ref, p.z_ref) + p.u_radial_mm * radial +
                              p.u_tangential_mm * hoop + p.u_axial_mm * Eigen::Vector3d::UnitY();
    p.x = x.x(), p.y = x.y(), p.z = x.z();
    p.e_hoop = 1e-4 * n(rng);
    p.e_axial = 1e-4 * n(rng);
    p.e_shear = 1e-4 * n(rng);
  }
  return f;
}

const NoiseFloorRow& Row(const NoiseFloor& n, const std::string& scope, double window) {
  for (const NoiseFloorRow& r : n.rows)
    if (r.scope == scope && r.window_mm == window) return r;
  throw std::runtime_error("no row " + scope);
}

TEST(NoiseFloor, IsTheSpreadAboutEachFramesMeanPooledOverPointsAndFrames) {
  std::mt19937 rng(3);
  std::vector<FrameField> fields{Reference()};
  for (int k = 1; k <= 4; ++k) fields.push_back(Stationary(fields.front(), k, rng));
  const NoiseFloor n = MeasureNoiseFloor(fields, {"A", "B"}, {20., 30.});
  EXPECT_EQ(n.frames, (std::vector<int>{1, 2, 3, 4}));  // the reference left out
  EXPECT_DOUBLE_EQ(n.stored_window_mm, 20.);
  const NoiseFloorRow& all = Row(n, "all", 0.);
  EXPECT_EQ(all.frames, 4);
  EXPECT_NEAR(all.u_radial_mm, 0.01, 0.0005);
  EXPECT_NEAR(all.u_tangential_mm, 0.005, 0.00025);  // the frames' offsets are not noise
  EXPECT_NEAR(all.u_axial_mm, 0.003, 0.00015);
  EXPECT_NEAR(all.e_hoop, 1e-4, 5e-6);
  EXPECT_NEAR(Row(n, "A", 0.).u_radial_mm, 0.01, 0.0007);
  EXPECT_EQ(Row(n, "A", 0.).samples + Row(n, "B", 0.).samples, all.samples);
  EXPECT_EQ(Row(n, "overlap", 0.).samples, 0);  // the pairs' ranges do not meet
  // Recomputed from the points: a gradient's noise falls as the window's area, (20/30)^2.
  const double w20 = Row(n, "all", 20.).e_hoop, w30 = Row(n, "all", 30.).e_hoop;
  std::printf("hoop strain spread at 20 mm %.0f, at 30 mm %.0f microstrain\n", 1e6 * w20,
              1e6 * w30);
  EXPECT_GT(w20, 0.);
  EXPECT_NEAR(w30 / w20, 4. / 9., 0.12);
  EXPECT_THROW(MeasureNoiseFloor({fields.front()}, {"A", "B"}, {}), Error);
}

}  // namespace
}  // namespace tubescope
