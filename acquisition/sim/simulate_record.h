// Renders a complete test record (spec/test-record.md) from a SimConfig, with the ground
// truth written to a separate folder that nothing in calibration/analysis reads.
#pragma once

#include <filesystem>

#include "acquisition/sim/sim_config.h"
#include "core/util/progress.h"

namespace tubescope::sim {

struct SimulateResult {
  int images = 0;
  double megapixels = 0.;  // output pixels rendered
  double seconds = 0.;
};

// Default truth folder: <record>/../<record name>.truth
std::filesystem::path DefaultTruthDir(const std::filesystem::path& record);

// `record` must not exist or be empty (an existing record is never overwritten); the same
// holds for `truth`. Files are written atomically (temporary name, then rename).
SimulateResult SimulateRecord(const SimConfig& config, const std::filesystem::path& record,
                              const std::filesystem::path& truth,
                              const ProgressCallback& progress = {});

}  // namespace tubescope::sim
