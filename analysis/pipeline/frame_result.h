// What one frame's processing produces: per pair the points from stereo and after the filters,
// the stagger of every moved pair, and for each method (corrected, uncorrected) the cylinder,
// the specimen frame, the mesh and the sections; the stage timings and warnings.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/fit/cylinder_fit.h"
#include "analysis/stagger/stagger_correction.h"
#include "analysis/surface/sections.h"
#include "analysis/surface/specimen_frame.h"
#include "analysis/surface/surface_mesh.h"
#include "analysis/uncertainty/uncertainty.h"
#include "core/record/measurement.h"

namespace tubescope {

// Result of one method (stagger-corrected, or not).
struct MethodResult {
  Method method = Method::kCorrected;
  CylinderFit cylinder;
  SpecimenFrame frame;
  std::vector<Eigen::Vector3f> points;  // merged cloud, specimen frame
  MeshResult mesh;                      // specimen frame, deviation from `cylinder`
  std::vector<Section> sections;
  std::optional<double> radius_sigma_mm;  // The cylinder radius's (calibration part)
};

struct FrameResult {
  std::map<std::string, std::size_t> raw_points;       // per pair, from stereo
  std::map<std::string, std::size_t> filtered_points;  // per pair, after the filters
  std::string reference_pair;                          // the pair the others are moved onto
  std::map<std::string, StaggerResult> stagger;        // per non-reference pair (applied)
  // Every estimate made of each pair's shift (geometric, learned), the applied
  // one among them.
  std::vector<StaggerEstimate> stagger_estimates;
  PairClouds filtered_clouds;  // each pair's cloud after the filters (world frame)
  // Each filtered point's matching sigma along the surface normal (mm; DIC clouds only).
  std::map<std::string, std::vector<float>> filtered_sigma;
  // Each shift's sigma (mm) along world x and z, the fit's and the calibration's
  // parts together; empty where not estimated.
  std::map<std::string, Eigen::Vector2d> stagger_sigma;
  MethodResult corrected, uncorrected;
  // The axis the sections are perpendicular to (world; the specimen's axis at rest); empty:
  // each method's own fitted axis.
  std::optional<Eigen::Vector3d> rest_axis;
  std::vector<StageTiming> timings;
  std::vector<std::string> warnings;
};

// Measurements of a processed frame as stored (corrected and uncorrected x mesh and fit).
std::vector<Measurement> FrameMeasurements(int frame, const FrameResult& out);

}  // namespace tubescope
