// The field bench's shape comparison: each frame's shape (stagger shift, section diameters by
// both estimators) measured as the frame pipeline measures it, from the reference frame's
// stereo cloud moved by the tracked material points instead of the frame's own stereo cloud,
// beside the stereo shape stored by `process`, both against the simulator's truth. The motion
// of a pair: its followed points' displacements (the stored field carried back to the world,
// each frame's stored stagger shift taken off), a rigid motion fitted to them, the rest
// interpolated at each cloud point from its nearest followed points in radial, tangential and
// axial components.
#pragma once

#include <filesystem>

#include "acquisition/sim/sim_rig.h"
#include "analysis/pipeline/pipeline_options.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope::bench {

// Prints a table per frame and the pooled errors of both shapes; `truth_dir` holds the
// simulator's diameters.csv; the record was processed with save_clouds (the reference
// frame's clouds are read back); `neighbours`: followed points per interpolation.
void PrintShapeFromTracks(const TestRecord& record, Database& db, const sim::SimRig& rig,
                          const std::filesystem::path& truth_dir, const PipelineOptions& o,
                          int neighbours = 6);

}  // namespace tubescope::bench
