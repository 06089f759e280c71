// A known field on a tube for the virtual instruments' tests: points every 4 degrees and 7 mm on
// a 100 mm tube, 0-600 mm high, all followed; u_r = 0.002 R, u_t = 0.0005 s (s the arc length
// from 0 degrees, -180 to 180), u_a = -0.001 (y - 300), each with noise of `noise` mm (their
// sigmas), and no strain of their own (NaN).
#pragma once

#include <cmath>
#include <random>

#include "analysis/fields/frame_field.h"

namespace tubescope::testing {

constexpr double kTubeRadiusMm = 100.;

inline FrameField Tube(double noise, unsigned seed) {
  constexpr double R = kTubeRadiusMm;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0., noise);
  FrameField f;
  for (double y = 0.; y <= 600.; y += 7.) {
    for (double deg = 0.; deg < 360.; deg += 4.) {
      FieldPoint p;
      const double th = deg * M_PI / 180.;
      p.x_ref = R * std::cos(th), p.y_ref = y, p.z_ref = R * std::sin(th), p.angle_deg = deg;
      p.u_radial_mm = 0.002 * R + n(rng);
      p.u_tangential_mm = 0.0005 * R * std::remainder(th, 2. * M_PI) + n(rng);
      p.u_axial_mm = -0.001 * (y - 300.) + n(rng);
      p.sigma_u_radial_mm = p.sigma_u_tangential_mm = p.sigma_u_axial_mm = noise;
      p.e_hoop = p.e_axial = p.e_shear = std::nan("");
      p.x = p.x_ref, p.y = p.y_ref, p.z = p.z_ref;  // followed
      f.points.push_back(p);
    }
  }
  return f;
}

}  // namespace tubescope::testing
