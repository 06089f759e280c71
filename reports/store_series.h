// Chart series built from the database (the report's curves):
// * DiameterSeries: the paper's Fig. 20 for one section, diameter against time, uncorrected,
//   corrected (the reported estimator: mesh where present, else fit) and the laser readings;
// * MetricSeries: its Fig. 21, one error metric per section as bars, uncorrected beside
//   corrected;
// * TimingSeries: processing time per frame (total and the main stages) of the run that last
//   processed each frame.
#pragma once

#include <vector>

#include "analysis/monitoring/metrics.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "reports/chart.h"

namespace tubescope {

// Series of done frames at `height_mm` (±0.5 mm), and the laser readings at that height.
std::vector<ChartSeries> DiameterSeries(Database& db, const std::vector<LaserReading>& laser,
                                        double height_mm);

enum class Metric { kMaxAbs, kMae, kMre, kRmse };
std::string ToString(Metric m);  // "M (mm)", "MAE (mm)", "MRE (%)", "RMSE (mm)"

// Bars per section (categorical x: 1..N with the labels "150 mm", ...) for the uncorrected
// and corrected reported estimator (mesh where the rows have it for that method, else fit).
// Pooled rows (NaN height) and rows without matched readings are left out.
struct MetricChart {
  std::vector<ChartSeries> series;
  std::vector<std::string> categories;
};
MetricChart MetricSeries(const std::vector<SectionMetrics>& rows, Metric metric);

// x = frame number, y = seconds: "total" and the stages "stereo + filters", "stagger",
// "cylinders", "meshing", for done frames with timings stored.
std::vector<ChartSeries> TimingSeries(Database& db);

}  // namespace tubescope
