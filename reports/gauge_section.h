// The report's virtual instruments section (docs/tracking.md): rig.yaml's gauges and
// extensometers over the test, each gauge beside its physical gauge where a gauge log is
// imported (with their difference), and against the load where a loading history is.
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "core/database/database.h"
#include "core/record/test_record.h"
#include "reports/cycle_table.h"
#include "reports/cycles_section.h"

namespace tubescope {

// Empty when the rig names no instrument or no frame has a field; a bad rig.yaml entry is
// shown as the section's one line. `stationary`: frames (first, last) shot before loading; each
// gauge's noise floor there (the spread of its readings, the reference frame left out) is drawn
// as a band about zero.
std::string GaugeSection(const TestRecord& record, Database& db, const CycleTable& table,
                         const ChartWriter& chart,
                         const std::optional<std::pair<int, int>>& stationary = std::nullopt);

}  // namespace tubescope
