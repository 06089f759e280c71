// Every frame of the record beside its place in the loading history, what the
// cameras measured (each section's corrected diameter, the bulge about the local axis, every
// pair's stagger), and the cycles built from them: what export --frames-csv / --cycles-csv and
// the report's Cycles section show.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/database/database.h"
#include "core/record/load_history.h"
#include "core/record/measurement.h"
#include "core/record/test_record.h"
#include "reports/bulge_history.h"

namespace tubescope {

struct FrameRecordRow {
  int frame = 0;
  double timestamp_s = 0.;
  std::optional<FrameLoad> load;         // inside an imported log
  std::map<double, double> diameter_mm;  // height -> corrected diameter (mesh, else fit)
  const FrameBulge* bulge = nullptr;     // into CycleTable::bulge
  std::vector<Stagger> staggers;
};

struct CycleRow {
  int cycle = 0;
  int first_frame = 0, last_frame = 0, frames = 0;
  double push_peak_mm = 0., pull_peak_mm = 0.;  // largest + / most - displacement
  std::optional<double> max_load_kN, min_load_kN;
  // Per section: the diameter change from the first processed frame with the largest |.| over
  // the cycle's frames, and the change where the load crosses zero at the cycle's end (linear
  // between the frames either side; none where the load does not cross zero there).
  std::map<double, double> peak_change_mm;
  std::map<double, std::optional<double>> residual_mm;
  std::optional<double> bulge_max_mm;
  bool onset = false;  // the bulge onset falls in this cycle
};

// Rows point into `bulge` and `frames`: moved, never copied.
struct CycleTable {
  CycleTable() = default;
  CycleTable(CycleTable&&) = default;
  CycleTable& operator=(CycleTable&&) = default;
  CycleTable(const CycleTable&) = delete;
  CycleTable& operator=(const CycleTable&) = delete;

  BulgeHistory bulge;
  std::vector<FrameRecordRow> frames;              // every frame of the record's index
  std::vector<double> heights;                     // sections with a diameter on some frame
  std::set<std::string> pairs;                     // pairs with a stagger on some frame
  std::map<double, double> reference_diameter_mm;  // the first processed frame's
  std::vector<CycleRow> cycles;                    // empty without an imported log
  const FrameRecordRow* onset = nullptr;           // the onset frame's row
};

CycleTable BuildCycleTable(const TestRecord& record, Database& db, BulgeHistory bulge);

// Frame -> height -> the corrected measurement a frame reports: the mesh width where there is
// one, else the circle fit (pointers into `measurements`).
std::map<int, std::map<double, const Measurement*>> ReportedMeasurements(
    const std::vector<Measurement>& measurements);

}  // namespace tubescope
