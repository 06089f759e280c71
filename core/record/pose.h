// Rigid poses follow one rule everywhere: an Eigen::Isometry3d named T_to_from maps
// coordinates in frame `from` to frame `to` (p_to = T_to_from * p_from), e.g. T_world_cam,
// T_right_left, T_design_scan (docs/conventions.md).
#pragma once

#include <Eigen/Geometry>

namespace tubescope {

struct PoseDelta {
  double degrees = 0.;      // rotation angle of a^-1 b
  double millimetres = 0.;  // distance between the two positions of `from`'s origin in `to`
};

// How far apart two estimates a, b of the same pose T_to_from are. The translation part is
// |t_a - t_b| (= |translation of a^-1 b|): for camera poses T_world_cam, the distance between
// the two camera centres.
PoseDelta PoseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// True when the 4x4 matrix is a rigid motion: orthonormal rotation with determinant +1
// (within `tolerance`) and last row (0, 0, 0, 1).
bool IsRigid(const Eigen::Matrix4d& m, double tolerance = 1e-6);

}  // namespace tubescope
