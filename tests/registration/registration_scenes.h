// Synthetic registration scenes with known truth, shared by the registration tests and
// tubescope_registration_bench: textured solids (colour from a smooth function of the surface
// position, as a printed box or a labelled can) and a loop of views around an object with
// feature matches between neighbouring views.
#pragma once

#include <Eigen/Core>

#include <random>
#include <vector>

#include "registration/icp.h"
#include "registration/multiview.h"
#include "registration/solid_model.h"

namespace tubescope::testing {

// The texture printed on the solids (0..1 per channel), a function of the true position.
Eigen::Vector3f Texture(const Eigen::Vector3f& p);

struct TexturedCloud {
  Cloud points;
  Colours colours;
};

// Points drawn uniformly at random on the solid's surface, one per spacing_mm^2 on average
// (so two samplings never share points), with the texture's colours plus colour noise
// `colour_sigma`, and position noise `sigma_mm`.
TexturedCloud TexturedSolid(const Solid& solid, double spacing_mm, double sigma_mm,
                            double colour_sigma, std::mt19937& rng);

// The first `components` components of the real Revit FVF line (tests/data/pcf, GPL v3),
// sampled at `spacing_mm` and centred on the origin (the file is in plant coordinates).
Cloud PipingDesign(int components, double spacing_mm);

// The paper's scan of a design: `removed` of the points cut away (a slab at low x, as an
// occlusion), noise `sigma_mm` added, then moved by T_scan_design.
Cloud Occluded(const Cloud& design, const Eigen::Isometry3d& T_scan_design, double removed,
               double sigma_mm, std::mt19937& rng);

// A random rigid motion: rotation by exactly `angle_deg` about a random axis through the
// origin, translation of exactly `translation_mm` in a random direction.
Eigen::Isometry3d RandomMotion(double angle_deg, double translation_mm, std::mt19937& rng);

struct LoopScene {
  MultiView views;                       // estimated poses in views.T_global_view
  std::vector<Eigen::Isometry3d> truth;  // true view -> global poses
};

struct LoopSceneOptions {
  int views = 6;
  double noise_angle_deg = 3., noise_translation_mm = 10.;  // injected into views 1..n-1
  bool drift = false;           // noise accumulates along the chain (pairwise drift) instead of
                                // independent per view
  int keypoints = 150;          // matches per neighbouring pair
  double point_sigma_mm = 0.3;  // measurement noise of each view
  unsigned seed = 1;
};

// Views of a 150 x 100 x 60 mm box from cameras 700 mm away on a circle around it (each sees
// the faces turned to it); links i -> i+1 and the closing link (n-1) -> 0.
LoopScene MakeLoopScene(const LoopSceneOptions& options);

// Mean rotation (deg) and translation (mm) of est_i * truth_i^-1 over views 1..n-1.
void LoopError(const std::vector<Eigen::Isometry3d>& estimate,
               const std::vector<Eigen::Isometry3d>& truth, double* angle_deg, double* mm);

}  // namespace tubescope::testing
