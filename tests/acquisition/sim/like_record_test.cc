// A simulated rig like a recorded one: whatever the record's world frame, every camera stands
// where the record's stands relative to the specimen's axis, the base plane and the lasers,
// with the record's own lens; the draws vary the test, never the rig.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "acquisition/sim/like_record.h"
#include "acquisition/sim/rig_family.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/true_calibration.h"

namespace tubescope::sim {
namespace {

// The frame of the specimen's axis foot on the base plane: x the lasers made horizontal, y up.
Eigen::Isometry3d SpecimenFrame(const Rig& rig, const Eigen::Vector3d& foot) {
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  const Eigen::Vector3d ex =
      (rig.lasers.axis_world - rig.lasers.axis_world.dot(up) * up).normalized();
  Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
  F.linear() << ex, up, ex.cross(up);
  F.translation() = foot;
  return F;
}

Eigen::Vector3d Foot(const Rig& rig, const Specimen& s) {
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  return s.base_world +
         (rig.specimen.base_point_world - s.base_world).dot(up) / s.axis.dot(up) * s.axis;
}

// The record moved into another world frame by `M` (as another world board would give).
void MoveWorld(const Eigen::Isometry3d& M, Rig& rig, Calibration& cal, RecordAxis& axis) {
  for (CameraCalibration& c : cal.cameras) c.T_world_cam = M * c.T_world_cam;
  rig.specimen.up_world = M.linear() * rig.specimen.up_world;
  rig.specimen.base_point_world = M * rig.specimen.base_point_world;
  rig.lasers.axis_world = M.linear() * rig.lasers.axis_world;
  axis.point_world = M * axis.point_world;
  axis.direction_world = M.linear() * axis.direction_world;
}

TEST(LikeRecord, EveryCameraStandsWhereTheRecordsStandsAroundTheSpecimen) {
  for (std::uint64_t seed : {7u, 31u, 58u}) {
    SCOPED_TRACE(::testing::Message() << "drawn rig " << seed);
    SimConfig drawn = DrawnRig(seed, 2);
    drawn.tilt_deg = 0.;  // the like rig keeps a tilt's size, not its direction
    const SimRig record_rig(drawn);
    Rig rig = record_rig.rig();
    Calibration cal = TrueCalibration(record_rig);
    const Specimen s = record_rig.SpecimenAt(0);
    RecordAxis axis{s.base_world, s.axis};
    const Eigen::Isometry3d F_record = SpecimenFrame(rig, Foot(rig, s));
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    M.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1., 0.2).normalized()).matrix();
    M.translation() = Eigen::Vector3d(-420., 95., 1300.);
    MoveWorld(M, rig, cal, axis);

    const SimConfig like = LikeRecord(rig, cal, axis);
    const SimRig like_rig(DrawLikeRecord(like, 3, 4));
    const Specimen ls = like_rig.SpecimenAt(0);
    const Eigen::Isometry3d F_like = SpecimenFrame(like_rig.rig(), Foot(like_rig.rig(), ls));
    ASSERT_EQ(like_rig.cameras().size(), record_rig.cameras().size());
    for (std::size_t i = 0; i < like_rig.cameras().size(); ++i) {
      const SimCamera& a = record_rig.cameras()[i];
      const SimCamera& b = like_rig.cameras()[i];
      const Eigen::Isometry3d pose_a = F_record.inverse() * a.T_world_cam;
      const Eigen::Isometry3d pose_b = F_like.inverse() * b.T_world_cam;
      EXPECT_LT((pose_a.translation() - pose_b.translation()).norm(), 1e-6) << a.id;
      EXPECT_LT((pose_a.linear() - pose_b.linear()).norm(), 1e-9) << a.id;
      EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
      EXPECT_NEAR(a.intrinsics.fx, b.intrinsics.fx, 1e-9);
      EXPECT_NEAR(a.intrinsics.dist[0], b.intrinsics.dist[0], 1e-12);
    }
    // The base point keeps its place off the axis (the sections' heights are taken from it).
    const Eigen::Vector3d off_a = F_record.inverse() * record_rig.rig().specimen.base_point_world;
    const Eigen::Vector3d off_b = F_like.inverse() * like_rig.rig().specimen.base_point_world;
    EXPECT_LT((off_a - off_b).norm(), 1e-6);
    EXPECT_DOUBLE_EQ(like_rig.rig().specimen.nominal_diameter_mm, rig.specimen.nominal_diameter_mm);
    EXPECT_EQ(like_rig.rig().specimen.sections_mm, rig.specimen.sections_mm);
  }
}

TEST(LikeRecord, DrawsVaryTheTestNotTheRig) {
  const SimRig record_rig(Preset("default", 1, 3));
  const SimConfig like = LikeRecord(record_rig.rig(), TrueCalibration(record_rig));
  const SimConfig a = DrawLikeRecord(like, 11, 8), b = DrawLikeRecord(like, 12, 8);
  EXPECT_EQ(DescribeConfig(a), DescribeConfig(DrawLikeRecord(like, 11, 8)));
  EXPECT_NE(DescribeConfig(a), DescribeConfig(b));
  for (const SimConfig* c : {&a, &b}) {
    EXPECT_EQ(c->frames, 8);
    EXPECT_GE(c->shift_from_frame, 1);
    EXPECT_LE(c->shift_from_frame, 7);
    EXPECT_GE(c->shift_mm.norm(), 1.);
    EXPECT_LE(c->shift_mm.norm(), 6.);
    EXPECT_FALSE(c->calibration_images);
    ASSERT_EQ(c->placed_cameras.size(), 4u);
    EXPECT_EQ(c->placed_cameras[2].position_world, like.placed_cameras[2].position_world);
  }
  EXPECT_NE(a.final_deformation.bulge_angle_rad, b.final_deformation.bulge_angle_rad);
  EXPECT_EQ(DrawLikeRecord(like, 11, 1).shift_from_frame, -1);  // one frame: nothing to knock
}

}  // namespace
}  // namespace tubescope::sim
