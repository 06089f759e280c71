// The specimen's own frame (paper 002 eq. 22-24, spec/test-record.md "Frames of reference"):
// origin where the fitted cylinder axis crosses the base plane, Y along the axis from base to
// top (sign from up_world), X the laser axis made perpendicular to Y, Z = X x Y. A point's Y
// coordinate in this frame is its height above the base plane.
#pragma once

#include <Eigen/Geometry>

#include "analysis/fit/cylinder_fit.h"
#include "core/record/rig.h"

namespace tubescope {

struct SpecimenFrame {
  Eigen::Isometry3d T_specimen_world = Eigen::Isometry3d::Identity();  // world -> specimen
  Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_world = Eigen::Vector3d::UnitX(), y_world = Eigen::Vector3d::UnitY(),
                  z_world = Eigen::Vector3d::UnitZ();

  Eigen::Vector3d ToSpecimen(const Eigen::Vector3d& p_world) const {
    return T_specimen_world * p_world;
  }
  double Height(const Eigen::Vector3d& p_world) const {
    return (p_world - origin_world).dot(y_world);
  }
};

// Throws Error when the laser axis is (nearly) parallel to the fitted axis.
SpecimenFrame MakeSpecimenFrame(const CylinderFit& fit, const Specimen& specimen,
                                const Lasers& lasers);

// The frame a frame's sections are measured in: Y along `rest_axis` (world; the specimen's axis
// at rest, sign from up_world), origin where the fitted axis crosses the base plane (the plane
// through base_point_world perpendicular to `rest_axis`), X the laser axis made perpendicular
// to Y. The base plate and the lasers do not move when the column sways, so a section at height
// h is the plane Y = h of this frame whatever the frame's fitted axis does. Throws Error as
// MakeSpecimenFrame does, or when the fitted axis is within 45 degrees of the base plane.
SpecimenFrame MakeSectionFrame(const CylinderFit& fit, const Eigen::Vector3d& rest_axis,
                               const Specimen& specimen, const Lasers& lasers);

}  // namespace tubescope
