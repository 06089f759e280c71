// `tubescope export --frames-csv / --cycles-csv` (docs/load-history.md).
// Frames: one row per frame of the record's index: frame, timestamp_s, load_kN,
// displacement_mm, drift_ratio, cycle, half_cycle (push / pull), peak (1 at its half-cycle's
// largest |displacement|), bulge_amplitude_mm, bulge_height_mm, bulge_angle_deg,
// bulge_band_mm (the noise band's upper edge), bulge_beyond_band, bulge_onset (1 on the
// onset frame), diameter_<H>_mm for
// every section, then stagger_<PAIR>_px_mm and stagger_<PAIR>_pz_mm for every moved pair.
// Loading columns are empty outside the log or without an import; measured ones where the
// frame is not processed.
// Cycles: one row per cycle of the imported log: cycle, first_frame, last_frame, frames,
// push_peak_mm, pull_peak_mm, max_load_kN, min_load_kN, bulge_max_mm, onset, and per section
// peak_change_<H>_mm, residual_<H>_mm (the diameter change where the load crosses zero at the
// cycle's end).
#pragma once

#include <filesystem>
#include <string>

#include "reports/cycle_table.h"

namespace tubescope {

std::string FramesCsv(const CycleTable& table);
std::string CyclesCsv(const CycleTable& table);
// Writes `csv` atomically; returns the number of data rows.
int WriteCsvFile(const std::string& csv, const std::filesystem::path& file);

}  // namespace tubescope
