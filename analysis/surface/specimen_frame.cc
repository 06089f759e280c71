#include "analysis/surface/specimen_frame.h"

#include <cmath>

#include "core/util/error.h"

namespace tubescope {

SpecimenFrame MakeSpecimenFrame(const CylinderFit& fit, const Specimen& specimen,
                                const Lasers& lasers) {
  SpecimenFrame f;
  Eigen::Vector3d y = fit.axis.normalized();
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
  // Axis point on the base plane (through base_point_world, perpendicular to the axis).
  const double t = (specimen.base_point_world - fit.point).dot(y);
  f.origin_world = fit.point + t * y;
  f.x_world = x;
  f.y_world = y;
  f.z_world = z;
  Eigen::Matrix3d R_world_specimen;
  R_world_specimen << x, y, z;
  f.T_specimen_world.linear() = R_world_specimen.transpose();
  f.T_specimen_world.translation() = -(R_world_specimen.transpose() * f.origin_world);
  return f;
}

}  // namespace tubescope
