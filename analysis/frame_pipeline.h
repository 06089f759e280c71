// One frame, end to end (docs/analysis.md): every pair's images -> stereo cloud in the world
// frame (stages 1-3) -> filters (2) -> stagger correction of every other pair onto the
// reference pair (4) -> for the corrected and the uncorrected merged cloud: cylinder fit and
// specimen frame (5), surface mesh (height field or Poisson) with radial deviation (6),
// sections (7).
#pragma once

#include <map>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "analysis/cloud_filters.h"
#include "analysis/cylinder_fit.h"
#include "analysis/height_field_mesh.h"
#include "analysis/measurement.h"
#include "analysis/sections.h"
#include "analysis/specimen_frame.h"
#include "analysis/stagger_correction.h"
#include "analysis/stereo_reconstruction.h"
#include "analysis/surface_mesh.h"
#include "analysis/uncertainty.h"
#include "calibration/calibration.h"
#include "core/rig.h"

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

// Result of one method (stagger-corrected, or not).
struct MethodOutput {
  Method method = Method::kCorrected;
  CylinderFit cylinder;
  SpecimenFrame frame;
  std::vector<Eigen::Vector3f> points;  // merged cloud, specimen frame
  MeshResult mesh;                      // specimen frame, deviation from `cylinder`
  std::vector<Section> sections;
  std::optional<double> radius_sigma_mm;  // issue 19: the cylinder radius's (calibration part)
};

struct FrameOutput {
  std::map<std::string, std::size_t> raw_points;       // per pair, from stereo
  std::map<std::string, std::size_t> filtered_points;  // per pair, after the filters
  std::string reference_pair;                          // the pair the others are moved onto
  std::map<std::string, StaggerResult> stagger;        // per non-reference pair (applied)
  // Every estimate made of each pair's shift (issue 21: "geometric", "learned"), the applied
  // one among them.
  std::vector<StaggerEstimate> stagger_estimates;
  PairClouds filtered_clouds;  // each pair's cloud after the filters (world frame)
  // Each filtered point's matching sigma along the surface normal (mm; DIC clouds only).
  std::map<std::string, std::vector<float>> filtered_sigma;
  // Issue 19: each shift's sigma (mm) along world x and z, the fit's and the calibration's
  // parts together; empty where not estimated.
  std::map<std::string, Eigen::Vector2d> stagger_sigma;
  MethodOutput corrected, uncorrected;
  std::vector<StageTiming> timings;
  std::vector<std::string> warnings;
};

// Stage 2's options for one pair's cloud: `base`, adapted to a DIC grid's spacing.
FilterOptions PairFilterOptions(const FilterOptions& base, const PairCloud& cloud);

// Calibration with its rectification maps, prepared once for many frames.
class PreparedCalibration {
 public:
  // `float_maps`: also the float rectification maps the DIC matcher (the default) needs (~15 MB
  // a camera); false saves them for SGBM-only processing.
  PreparedCalibration(const Calibration& calibration, const Rig& rig, bool float_maps = true);
  const Calibration& calibration() const { return calibration_; }
  const RectifyMaps& maps(const std::string& pair) const { return maps_.at(pair); }

 private:
  Calibration calibration_;
  std::map<std::string, RectifyMaps> maps_;
};

// `images`: camera id -> image. Throws Error naming the pair/camera when the frame cannot be
// measured (missing image, too few points, a fit that did not converge).
FrameOutput ProcessFrame(const std::map<std::string, cv::Mat>& images,
                         const PreparedCalibration& calibration, const Rig& rig,
                         const PipelineOptions& options = {});

// Stage 4 and the corrected method's stages 5-7 on the pairs' filtered clouds (world frame):
// fills out.stagger, out.corrected and the timings. Throws Error as ProcessFrame.
// `sigmas` (optional): each cloud's points' sigmas (FrameOutput::filtered_sigma), the fit
// weights of options.fit_weights.
void MeasureCorrected(const PairClouds& clouds, const std::string& reference_pair, const Rig& rig,
                      const PipelineOptions& options, FrameOutput& out,
                      const std::map<std::string, std::vector<float>>* sigmas = nullptr);

// Measurements of a processed frame as stored (corrected and uncorrected x mesh and fit).
std::vector<Measurement> FrameMeasurements(int frame, const FrameOutput& out);

}  // namespace tubescope
