// The options of one frame's processing, every stage's nested (docs/analysis.md): stored with
// each run and read back to reproduce its results.
#pragma once

#include <array>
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

// Stage 6's mesher: the height field r(theta, h) on a grid around the fitted axis (tens of ms)
// or PCL's Poisson reconstruction (about 1 s); docs/analysis.md compares them.
enum class Mesher { kHeightField, kPoisson };
constexpr std::array<NamedValue<Mesher>, 2> Names(Mesher) {
  return {{{Mesher::kHeightField, "height_field"}, {Mesher::kPoisson, "poisson"}}};
}

// Which stagger estimates a frame makes: the geometric fit, the learned network, or both (both
// stored, the geometric one applied).
enum class StaggerMode { kGeometric, kLearned, kBoth };
constexpr std::array<NamedValue<StaggerMode>, 3> Names(StaggerMode) {
  return {{{StaggerMode::kGeometric, "geometric"},
           {StaggerMode::kLearned, "learned"},
           {StaggerMode::kBoth, "both"}}};
}

// Which fits weigh each DIC point by its matching sigma along the surface normal (median sigma
// / sigma, sigma_weights.h): the cylinder and section circle fits, the geometric stagger fit,
// both, or none. Clouds without sigmas (the SGBM matcher) are unweighted whatever the choice.
enum class FitWeights { kNone, kFits, kStagger, kAll };
constexpr std::array<NamedValue<FitWeights>, 4> Names(FitWeights) {
  return {{{FitWeights::kNone, "none"},
           {FitWeights::kFits, "fits"},
           {FitWeights::kStagger, "stagger"},
           {FitWeights::kAll, "all"}}};
}

// What the sections are perpendicular to: the specimen's axis at rest (the corrected cylinder
// axis of the record's first frame), so that a section stays at its height above the base plate
// while the column sways; or each frame's own fitted axis (the sections tilt with the sway).
enum class SectionAxis { kRest, kFrame };
constexpr std::array<NamedValue<SectionAxis>, 2> Names(SectionAxis) {
  return {{{SectionAxis::kRest, "rest"}, {SectionAxis::kFrame, "frame"}}};
}

struct PipelineOptions {
  StereoOptions stereo;
  FilterOptions filter;
  StaggerOptions stagger;
  CylinderFitOptions cylinder{.max_points = 4000};  // docs/decisions.md, "Fits"
  Mesher mesher = Mesher::kHeightField;
  HeightFieldOptions height_field;
  MeshOptions mesh;  // the Poisson mesher's options
  SectionOptions section;
  std::string reference_pair;          // the pair that stays put; empty = the rig's first pair
  std::size_t min_pair_points = 5000;  // after the filters; fewer = the frame fails
  bool mesh_uncorrected = false;       // also mesh the uncorrected cloud (mesh-based uncorrected
                                       // diameters; costs one more Poisson run)
  UncertaintyOptions uncertainty;      // each corrected estimate's sigma
  // Which stagger estimates are made; the learned one uses the network of `stagger_model`.
  StaggerMode stagger_method = StaggerMode::kGeometric;
  // .pt file; empty = the model shipped in models/ (DefaultStaggerModel)
  std::string stagger_model;
  FitWeights fit_weights = FitWeights::kFits;
  SectionAxis section_axis = SectionAxis::kRest;
  bool WeighsFits() const {
    return fit_weights == FitWeights::kFits || fit_weights == FitWeights::kAll;
  }
  bool WeighsStagger() const {
    return fit_weights == FitWeights::kStagger || fit_weights == FitWeights::kAll;
  }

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
    v("section_axis", s.section_axis);
  }
  // Also checks that the reference pair is one of the rig's.
  void Check(const Rig& rig) const;
};

}  // namespace tubescope
