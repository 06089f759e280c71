// The validation family: every drawn rig is one a lab could film with (boards placeable and seen
// whole, the specimen's sections and the stagger band inside every image), the draws cover
// the ranges they promise, and a seed always gives the same rig.
#include <gtest/gtest.h>

#include <cmath>

#include "acquisition/sim/rig_family.h"
#include "acquisition/sim/sim_rig.h"

namespace tubescope::sim {
namespace {

bool Inside(const SimCamera& cam, const Eigen::Vector3d& p_world, double margin) {
  const Eigen::Vector3d p_cam = cam.T_world_cam.inverse() * p_world;
  if (p_cam.z() <= 0.) return false;
  const Eigen::Vector2d px = cam.intrinsics.Project(p_cam);
  return px.x() >= margin && px.y() >= margin && px.x() <= cam.intrinsics.width - 1 - margin &&
         px.y() <= cam.intrinsics.height - 1 - margin;
}

// The specimen's surface at height h where `cam` sees it (facing the camera) lies in its image.
bool SeesTheRing(const SimCamera& cam, const Specimen& s, double h) {
  for (int k = 0; k < 360; ++k) {
    const double theta = k * M_PI / 180.;
    const Eigen::Vector3d p = s.SurfacePoint(theta, h);
    const Eigen::Vector3d n = (p - s.AxisPoint(h)).normalized();
    if (n.dot(cam.center_world() - p) <= 0.) continue;
    if (!Inside(cam, p, 2.)) return false;
  }
  return true;
}

TEST(RigFamily, EveryDrawnRigCanBeFilmed) {
  int on_axis = 0, circles = 0, offset = 0, five_mp = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const SimConfig c = DrawnRig(seed, 6);
    const SimRig rig(c);  // validates the rig as a loaded rig.yaml would be
    for (int p = 0; p < c.pairs; ++p) EXPECT_NO_THROW(rig.StereoTargets(p));
    const Target world = rig.WorldTarget();
    double u0, v0, u1, v1;
    world.Extent(&u0, &v0, &u1, &v1);
    const Specimen last = rig.SpecimenAt(c.frames - 1);
    for (const SimCamera& cam : rig.cameras()) {
      for (const Eigen::Vector3d& corner :
           {Eigen::Vector3d(u0, v0, 0.), Eigen::Vector3d(u1, v0, 0.), Eigen::Vector3d(u0, v1, 0.),
            Eigen::Vector3d(u1, v1, 0.)}) {
        EXPECT_TRUE(Inside(cam, world.T_world_board * corner, 5.)) << cam.id << " world board";
      }
      for (double h : c.sections_mm) EXPECT_TRUE(SeesTheRing(cam, last, h)) << cam.id << " " << h;
      for (double h : {300., 650.}) EXPECT_TRUE(SeesTheRing(cam, last, h)) << cam.id << " band";
    }
    EXPECT_GE(c.nominal_diameter_mm, 100.);
    EXPECT_LE(c.nominal_diameter_mm, 400.);
    EXPECT_GE(c.baseline_mm, 120.);
    EXPECT_LE(c.baseline_mm, 350.);
    EXPECT_GE(c.intrinsics.fx / c.distance_mm, 0.8);  // px/mm on the axis
    EXPECT_LE(c.final_deformation.bulge_amplitude_mm, 10.);
    EXPECT_LE(c.final_deformation.bulge_ovality, 0.3);
    EXPECT_GE(c.shift_mm.norm(), 2.);
    EXPECT_LE(c.shift_mm.norm(), 6.);
    EXPECT_LT(c.shift_from_frame, c.frames);
    on_axis += std::abs(std::sin(c.final_deformation.bulge_angle_rad)) < 1e-9;
    circles += c.board.type == BoardType::kCirclesAsymmetric;
    offset += c.base_point_offset_mm.norm() > 0.;
    five_mp += c.intrinsics.width == 2448;
  }
  // Each kind the family promises is drawn often enough to be measured.
  EXPECT_GE(on_axis, 10);
  EXPECT_GE(circles, 10);
  EXPECT_GE(offset, 15);
  EXPECT_GE(five_mp, 3);
}

TEST(RigFamily, ASeedIsAlwaysTheSameRigAndPresetDrawnIsTheFamily) {
  EXPECT_EQ(DescribeConfig(DrawnRig(7, 6)), DescribeConfig(DrawnRig(7, 6)));
  EXPECT_EQ(DescribeConfig(Preset("drawn", 7, 6)), DescribeConfig(DrawnRig(7, 6)));
  EXPECT_NE(DescribeConfig(DrawnRig(7, 6)), DescribeConfig(DrawnRig(8, 6)));
  EXPECT_EQ(Preset("drawn", 7, 9).frames, 9);
  EXPECT_EQ(Preset("default", 3).seed, 3u);
  EXPECT_NE(DrawnRigSummary(DrawnRig(7)).find("px/mm"), std::string::npos);
}

// The base point offset lies on the base plane (perpendicular to the axis at rest through the
// specimen's base), so the record-format rule gives the true heights.
TEST(RigFamily, TheBasePointOffsetStaysOnTheBasePlane) {
  SimConfig c = Preset("default");
  c.base_point_offset_mm = Eigen::Vector2d(90., -60.);
  const SimRig rig(c);
  const Specimen s = rig.SpecimenAt(0);
  const Eigen::Vector3d d = rig.rig().specimen.base_point_world - s.base_world;
  EXPECT_NEAR(d.dot(s.axis), 0., 1e-9);
  EXPECT_NEAR(d.norm(), std::hypot(90., 60.), 1e-9);
}

}  // namespace
}  // namespace tubescope::sim
