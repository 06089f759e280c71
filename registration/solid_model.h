// Model evaluation against a solid of known shape (seed 001, Table 4): a registered model of a
// box or a can is moved onto the solid (ICP against points sampled on the solid's surface) and
// each model point's distance from the solid's surface gives the RMSE and the maximum.
#pragma once

#include <Eigen/Core>

#include <string>

#include "registration/icp.h"

namespace tubescope {

// A closed solid centred on the origin: a box of size x, y, z, or a cylinder of the given
// diameter and height with its axis along Y (both caps included).
struct Solid {
  enum class Kind { kBox, kCylinder } kind = Kind::kBox;
  Eigen::Vector3d box_size_mm = Eigen::Vector3d::Zero();
  double diameter_mm = 0., height_mm = 0.;
};

// "box:X,Y,Z" or "cylinder:D,H"; throws Error naming the expected form.
Solid ParseSolid(const std::string& s);
std::string ToString(const Solid& s);

// Points on the whole surface at about `spacing_mm`.
Cloud SampleSolid(const Solid& solid, double spacing_mm);
// Distance of p from the solid's surface (inside or outside).
double SurfaceDistance(const Solid& solid, const Eigen::Vector3d& p);

struct SolidEvaluation {
  Eigen::Isometry3d T_solid_model = Eigen::Isometry3d::Identity();  // the alignment used
  double rmse_mm = 0., max_mm = 0., mean_mm = 0.;
  std::size_t points = 0;
};

// Aligns the model (initial guess: centroids together, then `initial`) onto the solid with
// point-to-plane ICP and measures every model point's distance from its surface.
SolidEvaluation EvaluateAgainstSolid(
    const Cloud& model, const Solid& solid,
    const Eigen::Isometry3d& initial = Eigen::Isometry3d::Identity(), bool align = true);

}  // namespace tubescope
