// A processed frame's uncertainty (analysis/uncertainty/uncertainty.h has the parts): every
// corrected section's mesh and fit diameter gets its SigmaBudget, every shift its sigma, the
// corrected cylinder its radius sigma. Nothing is set where no pair's calibration has a
// covariance or options.uncertainty.samples is 0. The nominal measurements are not changed.
#pragma once

#include <map>
#include <string>

#include "analysis/pipeline/frame_result.h"
#include "analysis/pipeline/pipeline_options.h"
#include "analysis/stereo/stereo_reconstruction.h"
#include "calibration/calibration.h"
#include "core/record/rig.h"

namespace tubescope {

// `clouds`: the pairs' filtered clouds the frame was measured on; `raw`: the pairs' matches
// (DIC: with their sigma_px and disparity_px; other matchers: no matching part).
void EstimateUncertainty(FrameResult& out, const PairClouds& clouds,
                         const std::map<std::string, PairCloud>& raw,
                         const Calibration& calibration, const Rig& rig,
                         const PipelineOptions& options);

}  // namespace tubescope
