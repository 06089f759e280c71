// Virtual strain gauges' readings over the test as CSV (docs/tracking.md): one row per frame
// with a field, its timestamp (and, where a loading history is imported, the load, the
// displacement and the cycle), then per gauge its engineering strain (mm/mm), its sigma, the
// points it was fitted to and, where it has no value, why.
#pragma once

#include <filesystem>
#include <vector>

#include "analysis/fields/virtual_gauge.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

// Writes atomically; returns the frames written. Error naming the record when no frame has a
// field, or the file that cannot be written.
int WriteGaugesCsv(const TestRecord& record, Database& db, const std::vector<GaugeSpec>& gauges,
                   const std::filesystem::path& file);

}  // namespace tubescope
