// `tubescope export --csv`: one row per done frame and section height. The spec's columns come
// first (frame, timestamp_s, height_mm, diameter_mm), then the rest (docs/analysis.md):
// diameter_estimator (mesh, or fit where the mesh did not reach the laser line),
// diameter_fit_mm, uncorrected_diameter_mm (mesh if meshed, else fit), uncorrected_fit_mm,
// stagger_px_mm, stagger_pz_mm, stagger_rms_mm, cylinder_rms_mm, fit_rms_mm,
// laser_diameter_mm, error_mm (diameter - laser), uncorrected_error_mm, retry_failed, and
// (empty where not estimated) diameter_sigma_mm, diameter_fit_sigma_mm,
// stagger_sigma_px_mm, stagger_sigma_pz_mm, sigma_dominant (the budget's largest part).
#pragma once

#include <filesystem>
#include <string>

#include "analysis/monitoring/metrics.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

std::string ExportCsv(Database& db, const std::vector<LaserReading>& laser,
                      const MatchOptions& match = {});

// Writes the CSV atomically; returns the number of data rows.
int WriteExportCsv(const TestRecord& record, Database& db, const std::filesystem::path& file,
                   const MatchOptions& match = {});

// Metrics of the stored diameters against the laser readings, as an aligned text table.
std::string FormatMetricsTable(const std::vector<SectionMetrics>& metrics);

}  // namespace tubescope
