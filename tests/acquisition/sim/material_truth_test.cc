// The truth of a material point: its displacement is the difference of its positions, and the
// surface's Green-Lagrange strain around it is the closed form for a tube expanded radially, a
// tube ovalized, and zero for a rigid motion.
#include <gtest/gtest.h>

#include <cmath>

#include "acquisition/sim/material_truth.h"

namespace tubescope::sim {
namespace {

Specimen Tube() {
  Specimen s;
  s.radius_mm = 101.5;
  s.height_mm = 1200.;
  s.Prepare();
  return s;
}

TEST(MaterialTruth, ARigidMotionHasNoStrain) {
  const Specimen a = Tube();
  Specimen b = a;
  b.base_world += Eigen::Vector3d(3., -2., 1.);
  b.Prepare();
  for (double theta : {0., 1., 2.5, 4.}) {
    EXPECT_LT((MaterialDisplacement(a, b, theta, 300.) - Eigen::Vector3d(3., -2., 1.)).norm(),
              1e-9);
    const SurfaceStrain e = MaterialStrain(a, b, theta, 300.);
    EXPECT_NEAR(e.e_hoop, 0., 1e-9);
    EXPECT_NEAR(e.e_axial, 0., 1e-9);
    EXPECT_NEAR(e.e_shear, 0., 1e-9);
  }
}

TEST(MaterialTruth, ARadialExpansionStretchesTheHoopOnly) {
  const Specimen a = Tube();
  Specimen b = a;
  b.radius_mm += 1.;
  b.Prepare();
  const double R = a.radius_mm;
  const double hoop = 0.5 * ((R + 1.) * (R + 1.) / (R * R) - 1.);  // ~ 9.9e-3
  for (double theta : {0., 0.7, 3.}) {
    const SurfaceStrain e = MaterialStrain(a, b, theta, 450.);
    EXPECT_NEAR(e.e_hoop, hoop, 1e-7);
    EXPECT_NEAR(e.e_axial, 0., 1e-9);
    EXPECT_NEAR(e.e_shear, 0., 1e-9);
    EXPECT_NEAR(e.e1, hoop, 1e-7);
    EXPECT_NEAR(e.angle_rad, 0., 1e-6);
    EXPECT_NEAR(MaterialDisplacement(a, b, theta, 450.).norm(), 1., 1e-9);
  }
}

TEST(MaterialTruth, AnOvalizedTubeStretchesWhereItsRadiusGrows) {
  const Specimen a = Tube();
  Specimen b = a;
  b.deformation.ovalization_mm = 0.8;  // r = R + 0.8 cos 2 theta
  b.Prepare();
  const double R = a.radius_mm;
  // At theta = 0 the radius is R + 0.8 and does not change along the hoop: |dX/dtheta| = R + 0.8.
  EXPECT_NEAR(MaterialStrain(a, b, 0., 450.).e_hoop, 0.5 * (std::pow((R + 0.8) / R, 2) - 1.), 1e-7);
  EXPECT_NEAR(MaterialStrain(a, b, M_PI / 2, 450.).e_hoop, 0.5 * (std::pow((R - 0.8) / R, 2) - 1.),
              1e-7);
}

TEST(MaterialTruth, PrincipalStrainsOfAPureShearLieAt45Degrees) {
  SurfaceStrain s;
  s.e_shear = 1e-3;
  Principal(s);
  EXPECT_NEAR(s.e1, 1e-3, 1e-15);
  EXPECT_NEAR(s.e2, -1e-3, 1e-15);
  EXPECT_NEAR(s.angle_rad, M_PI / 4, 1e-12);
}

}  // namespace
}  // namespace tubescope::sim
