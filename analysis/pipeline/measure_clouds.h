// Stages 4-7 on the pairs' filtered clouds (world frame): the stagger of every other pair onto
// the reference pair, then for the merged cloud the cylinder fit and specimen frame, the mesh
// with its radial deviation, and the sections. The frame pipeline runs them once on the
// frame's clouds, the uncertainty once per drawn calibration.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "analysis/pipeline/frame_result.h"
#include "analysis/pipeline/pipeline_options.h"
#include "core/record/rig.h"

namespace tubescope {

// Where a re-measurement's fits start: a calibration draw moves the frame's points a little,
// so its fits start at the frame's own solutions. Empty: every fit finds its own start.
struct FitStarts {
  std::optional<CylinderStart> cylinder;        // the corrected cylinder fit's
  std::map<std::string, StaggerStart> stagger;  // per moved pair (the learned estimate: one
                                                // pass from its shift)
};

// Stages 5-7 of one method on its merged cloud (world frame): the cylinder fit (throws Error
// naming `label` when it does not converge), the specimen frame, the mesh when `mesh` (its
// failure is m.mesh.message), the sections; each stage's time appended to `timings` as
// "<stage>_<label>". `sigma` (empty, or one per merged point): the fits' weights. `start`: the
// cylinder fit's start (CylinderPrior). `rest_axis` (world): the sections are planes
// perpendicular to it (MakeSectionFrame); without, perpendicular to the frame's fitted axis.
void MeasureMethod(MethodResult& m, const std::vector<Eigen::Vector3f>& merged, const Rig& rig,
                   const PipelineOptions& options, bool mesh, const std::string& label,
                   std::vector<StageTiming>& timings, std::span<const float> sigma,
                   const std::optional<CylinderStart>& start = std::nullopt,
                   const std::optional<Eigen::Vector3d>& rest_axis = std::nullopt);

// Section `height_mm`'s frame from `m`'s specimen frame: the section frame of `rest_axis`
// (world), moved along its X and Z so that m's fitted axis crosses the height on its Y.
Eigen::Isometry3f SectionFromSpecimen(const MethodResult& m, const Eigen::Vector3d& rest_axis,
                                      double height_mm, const Rig& rig);

// The sigmas of the merged cloud (the reference pair's points, then each other pair's in the
// rig's order) when the cylinder and section fits are weighted; empty otherwise or when a pair
// has none.
std::vector<float> MergedSigma(const PairClouds& clouds, const std::string& reference_pair,
                               const Rig& rig, const PipelineOptions& options,
                               const std::map<std::string, std::vector<float>>& sigmas);

// Stage 4 and the corrected method's stages 5-7 on the pairs' filtered clouds (world frame):
// fills out.stagger, out.stagger_estimates, out.corrected and the timings. Throws Error naming
// the pair or method when a stagger estimate or the cylinder fit fails. `sigmas`: each cloud's
// points' sigmas (FrameResult::filtered_sigma; a pair without: unweighted), the fit weights of
// options.fit_weights. `rest_axis`: as MeasureMethod's.
void MeasureCorrected(const PairClouds& clouds, const std::string& reference_pair, const Rig& rig,
                      const PipelineOptions& options, FrameResult& out,
                      const std::map<std::string, std::vector<float>>& sigmas = {},
                      const FitStarts& starts = {},
                      const std::optional<Eigen::Vector3d>& rest_axis = std::nullopt);

}  // namespace tubescope
