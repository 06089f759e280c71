// The benches' simulated records: rendered once into a directory and reused, calibrated from
// their own views with `tubescope calibrate`'s code or given the simulator's exact
// calibration, processed into a fresh results directory each run.
#pragma once

#include <filesystem>
#include <string>

#include "acquisition/sim/sim_config.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope::bench {

// `dir`/record and `dir`/truth, rendered from `config` unless dir/record has a frame index
// already (then reused as it is).
void RenderOnce(const sim::SimConfig& config, const std::filesystem::path& dir);

// Calibrates `record` into its results: "calibrated" (from its own views; prints the verdict)
// or "true" (the simulator's calibration from `truth_dir`).
void CalibrateForBench(const TestRecord& record, Database& db, const std::string& calibration,
                       const std::filesystem::path& truth_dir);

}  // namespace tubescope::bench
