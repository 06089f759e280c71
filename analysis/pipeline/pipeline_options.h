// The options of one frame's processing, every stage's nested (docs/analysis.md): stored with
// each run and read back to reproduce its results.
#pragma once

#include <cstddef>
#include <map>
#include <string>

#include "analysis/cloud/cloud_filters.h"
#include "analysis/fit/cylinder_fit.h"
#include "analysis/stagger/stagger_correction.h"
#include "analysis/stereo/stereo_reconstruction.h"
#include "analysis/surface/height_field_mesh.h"
#include "analysis/surface/sections.h"
#include "analysis/surface/surface_mesh.h"
#include "analysis/uncertainty/uncertainty.h"
#include "core/record/rig.h"

namespace tubescope {

struct PipelineOptions {
  StereoOptions stereo;
  FilterOptions filter;
  StaggerOptions stagger;
  // max_points 4000 here (statistically ample: 0.09 s less per fit than 12000 at the same
  // accuracy, docs/analysis.md)
  CylinderFitOptions cylinder{.max_points = 4000};
  // "height_field" (default: r(θ, h) on a grid around the fitted axis, tens of ms) or
  // "poisson" (PCL's Poisson reconstruction with `mesh`, about 1 s); docs/analysis.md.
  std::string mesher = "height_field";
  HeightFieldOptions height_field;
  MeshOptions mesh;  // the Poisson mesher's options
  SectionOptions section;
  std::string reference_pair;          // the pair that stays put; empty = the rig's first pair
  std::size_t min_pair_points = 5000;  // after the filters; fewer = the frame fails
  bool mesh_uncorrected = false;       // also mesh the uncorrected cloud (mesh-based uncorrected
                                       // diameters; costs one more Poisson run)
  UncertaintyOptions uncertainty;      // issue 19: each corrected estimate's sigma
  // Issue 21: which stagger estimate corrects the cloud: "geometric" (the section fit, the
  // default), "learned" (the PointNet++ network of `stagger_model`) or "both" (both are
  // estimated and stored, the geometric one corrects).
  std::string stagger_method = "geometric";
  // .pt file; empty = the model shipped in models/ (DefaultStaggerModel)
  std::string stagger_model;
  // Issue 18: each DIC point weighed by its matching sigma along the surface normal (median
  // sigma / sigma, sigma_weights.h) in the cylinder and section circle fits ("fits", the
  // default), the geometric stagger fit ("stagger"), both ("all") or none ("none"). Measured
  // in docs/analysis.md: the fits' weights help the circle-fit diameters, the stagger's hurt.
  // Runs stored before the option existed (and with the SGBM matcher: no sigmas) are unweighted.
  std::string fit_weights = "fits";
  bool WeighsFits() const { return fit_weights == "fits" || fit_weights == "all"; }
  bool WeighsStagger() const { return fit_weights == "stagger" || fit_weights == "all"; }
  // Per moved pair, where the geometric stagger fit starts (StaggerStart; the calibration
  // draws start at the frame's own solution). Not an option of a run: not stored.
  std::map<std::string, StaggerStart> stagger_starts;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("stereo", s.stereo);
    v("filter", s.filter);
    v("stagger", s.stagger);
    v("cylinder", s.cylinder);
    v("mesher", s.mesher);
    v("height_field", s.height_field);
    v("mesh", s.mesh);
    v("section", s.section);
    v("reference_pair", s.reference_pair);
    v("min_pair_points", s.min_pair_points);
    v("mesh_uncorrected", s.mesh_uncorrected);
    v("uncertainty", s.uncertainty);
    v("stagger_method", s.stagger_method);
    v("stagger_model", s.stagger_model);
    v("fit_weights", s.fit_weights);
    v.Runtime("stagger_starts", s.stagger_starts);
  }
  // Also checks that the reference pair is one of the rig's.
  void Check(const Rig& rig) const;
};

}  // namespace tubescope
