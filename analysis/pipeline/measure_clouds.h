// Stages 4-7 on the pairs' filtered clouds (world frame): the stagger of every other pair onto
// the reference pair, then for the merged cloud the cylinder fit and specimen frame, the mesh
// with its radial deviation, and the sections. The frame pipeline runs them once on the
// frame's clouds, the uncertainty once per drawn calibration.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "analysis/pipeline/frame_output.h"
#include "analysis/pipeline/pipeline_options.h"
#include "core/record/rig.h"

namespace tubescope {

// Stages 5-7 of one method on its merged cloud (world frame): the cylinder fit (throws Error
// naming `label` when it does not converge), the specimen frame, the mesh when `mesh` (its
// failure is m.mesh.message), the sections; each stage's time appended to `timings` as
// "<stage>_<label>". `sigma` (null, or one per merged point): the fits' weights.
void MeasureMethod(MethodOutput& m, const std::vector<Eigen::Vector3f>& merged, const Rig& rig,
                   const PipelineOptions& options, bool mesh, const std::string& label,
                   std::vector<StageTiming>& timings, const std::vector<float>* sigma);

// The sigmas of the merged cloud (the reference pair's points, then each other pair's in the
// rig's order) when the cylinder and section fits are weighted; empty otherwise or when a pair
// has none.
std::vector<float> MergedSigma(const PairClouds& clouds, const std::string& reference_pair,
                               const Rig& rig, const PipelineOptions& options,
                               const std::map<std::string, std::vector<float>>* sigmas);

// Stage 4 and the corrected method's stages 5-7 on the pairs' filtered clouds (world frame):
// fills out.stagger, out.corrected and the timings. Throws Error as ProcessFrame.
// `sigmas` (optional): each cloud's points' sigmas (FrameOutput::filtered_sigma), the fit
// weights of options.fit_weights.
void MeasureCorrected(const PairClouds& clouds, const std::string& reference_pair, const Rig& rig,
                      const PipelineOptions& options, FrameOutput& out,
                      const std::map<std::string, std::vector<float>>* sigmas = nullptr);

}  // namespace tubescope
