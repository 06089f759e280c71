// The report's comparison of the stagger estimates: where a record was processed
// with `--stagger both`, the geometric and the learned shift of each moved pair over time and a
// table of their differences and costs.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/record/measurement.h"
#include "reports/cycles_section.h"

namespace tubescope {

// Empty when no frame has a learned estimate. `time_of`: frame -> timestamp (s).
std::string StaggerMethodsSection(const std::vector<std::pair<int, StaggerEstimateRow>>& estimates,
                                  const std::map<int, double>& time_of, const ChartWriter& chart);

}  // namespace tubescope
