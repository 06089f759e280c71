// The report's displacement and strain section (docs/tracking.md): where the record has fields,
// a table of what was followed, the peak hoop strain over time and against the load, the
// strain at the bulge (the last frame's peak hoop strain point followed back through the test),
// and unwrapped hoop- and axial-strain maps at the chosen frames.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/database/database.h"
#include "core/record/test_record.h"
#include "reports/cycle_table.h"
#include "reports/cycles_section.h"

namespace tubescope {

// Writes `img` as `stem`.png in the report's folder and returns its HTML.
using ImageWriter = std::function<std::string(const std::string& stem, const cv::Mat& img,
                                              const std::string& title)>;

// Empty when no frame has a field. `frames`: those mapped (the first and last with a field when
// empty or none has one); `table`: the frames' loads, when a loading history is imported.
std::string StrainSection(const TestRecord& record, Database& db, const CycleTable& table,
                          const std::vector<int>& frames, const ChartWriter& chart,
                          const ImageWriter& image);

}  // namespace tubescope
