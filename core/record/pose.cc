#include "core/record/pose.h"

#include <cmath>

namespace tubescope {

PoseDelta PoseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(a.linear().transpose() * b.linear()));
  return {std::abs(aa.angle()) * 180. / M_PI, (a.translation() - b.translation()).norm()};
}

bool IsRigid(const Eigen::Matrix4d& m, double tolerance) {
  if (!m.allFinite()) return false;
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const bool orthonormal = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() <= tolerance;
  const bool last_row = (m.row(3) - Eigen::RowVector4d(0., 0., 0., 1.)).norm() <= tolerance;
  return orthonormal && last_row && std::abs(r.determinant() - 1.) <= tolerance;
}

}  // namespace tubescope
