// The paper's Fig. 20 for one section: diameter against time, uncorrected, corrected (the
// reported estimator: mesh where present, else fit) and the laser readings, from the store.
#pragma once

#include <vector>

#include "core/store.h"
#include "core/test_record.h"
#include "reports/chart.h"

namespace tubescope {

// Series of done frames at `height_mm` (±0.5 mm), and the laser readings at that height.
std::vector<ChartSeries> DiameterSeries(const Store& store, const std::vector<LaserReading>& laser,
                                        double height_mm);

}  // namespace tubescope
