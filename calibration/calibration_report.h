#pragma once

#include "core/record/test_record.h"

namespace tubescope {
struct CalibrationSummary;
// results/calibration/report.html with a coverage picture per camera (detected corners drawn
// on one of its images), a histogram of per-view errors and the quality tables.
void WriteCalibrationReport(const TestRecord& record, const CalibrationSummary& run);
}  // namespace tubescope
