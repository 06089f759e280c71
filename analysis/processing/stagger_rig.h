// The rig a learned stagger model was trained for, and the check that a record's rig is one
// like it. The network sees the arcs of the tube each pair films: their angular separation
// around the axis, their width (the cameras' distance against the tube's diameter) and the
// tube's curvature. A model applied to a rig whose arcs it never saw is silently wrong
// (docs/stagger-learned.md, "Which rigs a model serves"), so the model's provenance JSON
// (<model>.json) carries the envelope of its training rigs and `process` checks it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/record/rig.h"

namespace tubescope {

struct Calibration;

// One rig's geometry as the network sees it: the angle between the two pairs' camera midpoints
// around the specimen's axis (deg, in the plane perpendicular to up_world through
// base_point_world), each pair's midpoint's distance from that axis (mm), the tube's nominal
// diameter (mm). Throws Error when the rig does not have two calibrated pairs.
struct StaggerRigGeometry {
  double pair_separation_deg = 0.;
  std::vector<double> distance_mm;  // per pair, in the rig's order
  double diameter_mm = 0.;
};
StaggerRigGeometry MeasureStaggerRigGeometry(const Rig& rig, const Calibration& calibration);

// The training rigs' ranges, and how far outside them a rig may lie: separation ± 10°, distance
// and diameter ± 15 % (docs/stagger-learned.md).
struct StaggerRigEnvelope {
  double separation_deg[2] = {1e9, -1e9};
  double distance_mm[2] = {1e9, -1e9};
  double diameter_mm[2] = {1e9, -1e9};
  int rigs = 0;
  void Add(const StaggerRigGeometry& g);
  // Empty when `g` is like the training rigs; else what lies outside, one clause each
  // ("the pairs are 110° apart, the model's 90-90°").
  std::string Outside(const StaggerRigGeometry& g) const;
};

// The envelope of processed records' rigs (each record's rig.yaml and results/calibration.yaml);
// Error naming the record when one lacks either.
StaggerRigEnvelope RecordsRigEnvelope(const std::vector<std::string>& record_dirs);

// The envelope in <model>.json's "rig" key, written by train-stagger; nullopt when the file or
// the key is absent (a model trained before it was recorded). Throws Error naming the file and
// key when it is malformed.
std::optional<StaggerRigEnvelope> ReadStaggerRigEnvelope(const std::filesystem::path& model);
std::string StaggerRigEnvelopeJson(const StaggerRigEnvelope& envelope);  // the "rig" value

// Throws OptionError (the stagger method) naming the model, what lies outside its rigs and
// `tubescope train-stagger` when the record's rig is not like the model's; warns (and returns)
// when the model records no rig.
void CheckStaggerModelCoversRig(const std::filesystem::path& model, const Rig& rig,
                                const Calibration& calibration);

}  // namespace tubescope
