#include "analysis/surface/specimen_frame.h"

#include <cmath>

#include "core/util/error.h"

namespace tubescope {

namespace {

// The frame with Y along `y` (unit, sign from up_world), X the laser axis made perpendicular to
// it, origin `origin`.
SpecimenFrame FrameAlong(Eigen::Vector3d y, const Eigen::Vector3d& origin, const Specimen& specimen,
                         const Lasers& lasers) {
  SpecimenFrame f;
  if (y.dot(specimen.up_world) < 0.) y = -y;
  const Eigen::Vector3d laser = lasers.axis_world.normalized();
  Eigen::Vector3d x = laser - laser.dot(y) * y;
  if (x.norm() < 0.1) {
    throw Error(
        "the laser axis (lasers.axis_world) is within 6 degrees of the fitted specimen "
        "axis; the specimen frame's X axis is undefined");
  }
  x.normalize();
  const Eigen::Vector3d z = x.cross(y);
  f.origin_world = origin;
  f.x_world = x;
  f.y_world = y;
  f.z_world = z;
  Eigen::Matrix3d R_world_specimen;
  R_world_specimen << x, y, z;
  f.T_specimen_world.linear() = R_world_specimen.transpose();
  f.T_specimen_world.translation() = -(R_world_specimen.transpose() * f.origin_world);
  return f;
}

}  // namespace

SpecimenFrame MakeSpecimenFrame(const CylinderFit& fit, const Specimen& specimen,
                                const Lasers& lasers) {
  Eigen::Vector3d y = fit.axis.normalized();
  if (y.dot(specimen.up_world) < 0.) y = -y;
  // Axis point on the base plane (through base_point_world, perpendicular to the axis).
  const double t = (specimen.base_point_world - fit.point).dot(y);
  return FrameAlong(y, fit.point + t * y, specimen, lasers);
}

SpecimenFrame MakeSectionFrame(const CylinderFit& fit, const Eigen::Vector3d& rest_axis,
                               const Specimen& specimen, const Lasers& lasers) {
  Eigen::Vector3d y = rest_axis.normalized();
  if (y.dot(specimen.up_world) < 0.) y = -y;
  const Eigen::Vector3d a = fit.axis.normalized();
  const double along = a.dot(y);
  if (std::abs(along) < std::sqrt(0.5)) {
    throw Error("the fitted specimen axis is more than 45 degrees from the axis at rest");
  }
  // Where the fitted axis crosses the base plane (through base_point_world, perpendicular to y).
  const double s = (specimen.base_point_world - fit.point).dot(y) / along;
  return FrameAlong(y, fit.point + s * a, specimen, lasers);
}

}  // namespace tubescope
