// A stereo pair's 24 calibration parameters (calibration_covariance.h's order) and a
// covariance for tests: a 1600 x 1200 pair like the default rig's (the right camera 330 mm to
// the side, turned towards the left one's axis), the covariance with the default
// calibration's magnitudes (sigma fx 0.25 px, cx 0.35 px, k1 8e-4, R 1e-4 rad, T 0.02-0.08 mm)
// and correlations between fx and fy and between the rotation and the translation.
#pragma once

#include <Eigen/Core>

#include "calibration/calibration_covariance.h"

namespace tubescope::testing {

inline Eigen::VectorXd ExamplePairParameters() {
  Eigen::VectorXd p(kPairParameters);
  p << 2400., 2400., 800., 600., -0.08, 0.1, 1e-4, -2e-4, 0., 2410., 2405., 790., 610., -0.07,
      0.09, 0., 1e-4, 0., 0.01, -0.25, 0.005, 330., 2., 40.;
  return p;
}

inline Eigen::MatrixXd ExamplePairCovariance() {
  Eigen::VectorXd s(kPairParameters);
  s << 0.25, 0.24, 0.35, 0.3, 8e-4, 6e-3, 6e-5, 6e-5, 1.4e-2, 0.25, 0.24, 0.35, 0.3, 9e-4, 8e-3,
      6e-5, 6e-5, 2e-2, 9e-5, 1.5e-4, 4e-5, 0.02, 0.013, 0.08;
  Eigen::MatrixXd corr = Eigen::MatrixXd::Identity(kPairParameters, kPairParameters);
  corr(0, 1) = corr(1, 0) = 0.9;
  corr(9, 10) = corr(10, 9) = 0.9;
  corr(19, 21) = corr(21, 19) = -0.6;
  return s.asDiagonal() * corr * s.asDiagonal();
}

}  // namespace tubescope::testing
