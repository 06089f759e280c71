// The report's virtual instruments section (docs/tracking.md): rig.yaml's gauges and
// extensometers over the test, each gauge beside its physical gauge where a gauge log is
// imported (with their difference), and against the load where a loading history is.
#pragma once

#include <string>

#include "core/database/database.h"
#include "core/record/test_record.h"
#include "reports/cycle_table.h"
#include "reports/cycles_section.h"

namespace tubescope {

// Empty when the rig names no instrument or no frame has a field; a bad rig.yaml entry is
// shown as the section's one line.
std::string GaugeSection(const TestRecord& record, Database& db, const CycleTable& table,
                         const ChartWriter& chart);

}  // namespace tubescope
