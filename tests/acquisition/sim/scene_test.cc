// The renderer's geometry against analytic truth: depth of the undeformed (tilted) cylinder
// from the exact ray-cylinder intersection, hit points on the deformed surface model, and
// the truth diameters.
#include "acquisition/sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "acquisition/sim/render.h"
#include "acquisition/sim/sim_rig.h"

namespace tubescope::sim {
namespace {

// Exact nearest intersection of a ray with an infinite cylinder (axis p0 + s a, radius R).
std::optional<double> RayCylinder(const Ray& ray, const Eigen::Vector3d& p0,
                                  const Eigen::Vector3d& a, double R) {
  const Eigen::Vector3d oc = ray.origin - p0;
  const Eigen::Vector3d d = ray.dir - ray.dir.dot(a) * a;
  const Eigen::Vector3d o = oc - oc.dot(a) * a;
  const double A = d.squaredNorm(), B = 2. * d.dot(o), C = o.squaredNorm() - R * R;
  const double disc = B * B - 4. * A * C;
  if (disc < 0.) return std::nullopt;
  // Numerically stable root.
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  const double t1 = q / A, t2 = C / q;
  const double t = std::min(t1, t2) > 0. ? std::min(t1, t2) : std::max(t1, t2);
  if (t <= 0.) return std::nullopt;
  return t;
}

TEST(SimScene, DepthOfUndeformedCylinderIsAnalytic) {
  SimRig rig(Preset("undeformed"));
  const Scene scene = rig.FrameScene(0);
  const Specimen& s = *scene.specimen;
  for (const SimCamera& cam : rig.cameras()) {
    int checked = 0;
    double worst = 0.;
    for (int v = 40; v < cam.intrinsics.height; v += 53) {
      for (int u = 30; u < cam.intrinsics.width; u += 47) {
        const Eigen::Vector2d px(u + 0.37, v + 0.61);
        const Eigen::Vector3d d_cam = cam.intrinsics.PixelRay(px);
        const Ray ray{cam.T_world_cam.translation(), cam.T_world_cam.linear() * d_cam};
        const Hit hit = scene.Cast(ray, 1e-4);
        if (hit.object != Hit::Object::kSpecimen) continue;
        const auto t = RayCylinder(ray, s.base_world, s.axis, s.radius_mm);
        ASSERT_TRUE(t.has_value());
        const double depth = DepthAt(scene, cam, px);
        const double analytic = *t * d_cam.z();
        worst = std::max(worst, std::abs(depth - analytic));
        ++checked;
      }
    }
    EXPECT_GT(checked, 100) << cam.id;
    EXPECT_LT(worst, 0.01) << cam.id << ": mm";
  }
}

TEST(SimScene, HitsLieOnTheDeformedSurfaceModel) {
  SimRig rig(Preset("default"));
  const int last = rig.config().frames - 1;
  const Scene scene = rig.FrameScene(last);
  const Specimen& s = *scene.specimen;
  EXPECT_GT(s.deformation.bulge_amplitude_mm, 7.);
  EXPECT_GT(std::abs(s.deformation.sway_top_mm), 10.);
  const SimCamera& cam = rig.CamerasAt(last)[0];
  int checked = 0;
  double worst = 0.;
  for (int v = 20; v < cam.intrinsics.height; v += 29) {
    for (int u = 20; u < cam.intrinsics.width; u += 31) {
      const Eigen::Vector3d d_cam = cam.intrinsics.PixelRay({u, v});
      const Ray ray{cam.T_world_cam.translation(), cam.T_world_cam.linear() * d_cam};
      const Hit hit = scene.Cast(ray, 1e-4);
      if (hit.object != Hit::Object::kSpecimen) continue;
      double theta = 0., h = 0.;
      s.Implicit(hit.point, &theta, &h);
      // The material point (theta, h) of the model is where the ray hit.
      worst = std::max(worst, (s.SurfacePoint(theta, h) - hit.point).norm());
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_LT(worst, 1e-6) << "mm";
}

TEST(SimScene, TrueDiametersMatchTheSurfaceModel) {
  SimRig rig(Preset("default"));
  const SimConfig& c = rig.config();
  // Undeformed first frame: the true (not nominal) diameter everywhere.
  const Specimen s0 = rig.SpecimenAt(0);
  for (double h : c.sections_mm) {
    EXPECT_NEAR(s0.WidthAlongX(h), c.nominal_diameter_mm + c.diameter_offset_mm, 1e-9);
  }
  const Specimen s = rig.SpecimenAt(c.frames - 1);
  // Where the fibre at theta crosses the plane perpendicular to the axis at Y, along e_x:
  // bisection on the material height (the fibre's place along the axis grows with it).
  auto crossing = [&](double theta, double Y) {
    double lo = 0., hi = c.specimen_height_mm;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((s.SurfacePoint(theta, mid) - s.base_world).dot(s.axis) < Y ? lo : hi) = mid;
    }
    return (s.SurfacePoint(theta, lo) - s.base_world).dot(s.e_x);
  };
  for (double h : c.sections_mm) {
    // Width along X in the plane at h = the two fibres' crossings (theta 0 and pi) apart.
    EXPECT_NEAR(s.WidthAlongX(h), crossing(0., h) - crossing(M_PI, h), 1e-7);
    // The material section at h: tilted by the bending and moved by the shortening, so its
    // own width differs a little (well under the 0.1 mm the diameters are judged at).
    const double section = (s.SurfacePoint(0., h) - s.SurfacePoint(M_PI, h)).norm();
    EXPECT_NEAR(s.WidthAlongX(h), section, 0.05);
    // Both surface points are on the surface.
    EXPECT_NEAR(s.Implicit(s.SurfacePoint(0., h)), 0., 1e-9);
    EXPECT_NEAR(s.Implicit(s.SurfacePoint(M_PI, h)), 0., 1e-9);
  }
  // The bulge makes the lower section wider than the upper one at the end of the test.
  EXPECT_GT(s.WidthAlongX(c.sections_mm[0]), s.WidthAlongX(c.sections_mm[1]) + 2.);
}

TEST(SimScene, DeformationHistory) {
  SimRig rig(Preset("default"));
  const int n = rig.config().frames;
  EXPECT_EQ(rig.DeformationAt(0).bulge_amplitude_mm, 0.);
  EXPECT_EQ(rig.DeformationAt(0).sway_top_mm, 0.);
  for (int f = 1; f < n; ++f) {
    EXPECT_GT(rig.DeformationAt(f).bulge_amplitude_mm, rig.DeformationAt(f - 1).bulge_amplitude_mm);
    // Sway alternates in sign with growing magnitude.
    EXPECT_LT(rig.DeformationAt(f).sway_top_mm * rig.DeformationAt(f - 1).sway_top_mm, 1e-12);
  }
  EXPECT_NEAR(std::abs(rig.DeformationAt(n - 1).sway_top_mm), 15., 1e-9);
  // Pair B moves from the configured frame on; pair A never does.
  const int k = rig.config().shift_from_frame;
  ASSERT_GT(k, 0);
  EXPECT_EQ(rig.ShiftAt(k - 1, "cam2").norm(), 0.);
  EXPECT_NEAR(rig.ShiftAt(k, "cam3").norm(), 4.0, 1e-9);
  EXPECT_EQ(rig.ShiftAt(n - 1, "cam0").norm(), 0.);
  EXPECT_TRUE((rig.CamerasAt(k)[2].center_world() - rig.cameras()[2].center_world())
                  .isApprox(rig.config().shift_mm));
}

}  // namespace
}  // namespace tubescope::sim
