// Virtual strain gauges' and extensometers' readings over the test as CSV (docs/tracking.md): one
// row per frame with a field, its timestamp (and, where a loading history is imported, the load,
// the displacement and the cycle), then per gauge its engineering strain (mm/mm), its sigma, the
// points it was fitted to and, where it has no value, why; per extensometer its change of length
// (mm) and sigma, its strain and sigma, its points and why it has no value. A gauge whose name
// is a channel of the imported gauge log (tubescope gauge-log import) also gets that physical
// gauge's reading at the frame's time and the virtual one's difference from it.
#pragma once

#include <filesystem>
#include <vector>

#include "analysis/fields/virtual_instruments.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

// What was written: the frames, and the last frame with each instrument's reading there.
struct GaugesWritten {
  int frames = 0;
  int last_frame = 0;
  std::vector<GaugeReading> last;                       // one per gauge, in order
  std::vector<ExtensometerReading> last_extensometers;  // one per extensometer, in order
};
// Writes atomically. Error naming the record when no frame has a field, or the file that
// cannot be written.
GaugesWritten WriteGaugesCsv(const TestRecord& record, Database& db,
                             const VirtualInstruments& instruments,
                             const std::filesystem::path& file);

}  // namespace tubescope
