// `tubescope export --frames-csv` (issue 20): one row per frame of the record's index, the
// frame's place in the imported loading history (`tubescope load-history import`) beside what
// the cameras measured: frame, timestamp_s, load_kN, displacement_mm, drift_ratio, cycle,
// half_cycle (push / pull), peak (1 at its half-cycle's largest |displacement|), then
// stagger_<PAIR>_px_mm and stagger_<PAIR>_pz_mm for every moved pair (empty where the frame is
// not processed). Loading columns are empty outside the log or without an import.
#pragma once

#include <filesystem>
#include <string>

#include "core/database.h"
#include "core/test_record.h"

namespace tubescope {

std::string FramesCsv(const TestRecord& record, Database& db);
// Writes it atomically; returns the number of data rows.
int WriteFramesCsv(const TestRecord& record, Database& db, const std::filesystem::path& file);

}  // namespace tubescope
