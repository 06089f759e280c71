// The report's Cycles section: the bulge about the local axis over the frames with
// its noise band and the onset marked, and, with a loading history imported, the hysteresis
// loops (each section's diameter change and the bulge against displacement and load) and the
// table of cycles.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "reports/chart.h"
#include "reports/cycle_table.h"

namespace tubescope {

// Renders a chart to `stem`.png (and .svg) and returns its HTML.
using ChartWriter = std::function<std::string(const std::string& stem,
                                              const std::vector<ChartSeries>& series,
                                              const ChartOptions& options)>;

std::string CyclesSection(const CycleTable& table, const ChartWriter& chart);

}  // namespace tubescope
