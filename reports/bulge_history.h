// The bulge amplitude of every processed frame about its local axis (analysis/
// local_bulge.h), against the first processed frame's undeformed radius profile, and the onset
// of local buckling: what export --frames-csv / --cycles-csv, the report's Cycles section and
// the console's event read. Computed from the stored meshes (results/meshes/), not stored.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "analysis/monitoring/local_bulge.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

struct FrameBulge {
  int frame = 0;
  double timestamp_s = 0.;
  LocalBulge bulge;
};

struct BulgeHistory {
  std::vector<FrameBulge> frames;  // done frames with a mesh, in frame order
  BulgeBand band;
  std::optional<BulgeOnset> onset;  // index into frames
  double noise_k = 0.;
  const FrameBulge* Find(int frame) const;
};

// The baseline when nothing says where the first cycle ends: a sixth of the measured frames,
// at least 3.
int DefaultBaselineFrames(std::size_t measured_frames);
// Sets band and onset from the first `baseline_frames` measured frames after the reference.
void LocateOnset(BulgeHistory* history, int baseline_frames);

// Band and onset not yet located (LocateOnset; BuildCycleTable does it). `progress(done,
// total)` after each frame, where given. Throws InputError naming a mesh file
// that cannot be read.
BulgeHistory ComputeBulgeHistory(const TestRecord& record, Database& db,
                                 const LocalBulgeOptions& options = {},
                                 const std::function<void(int, int)>& progress = {});

}  // namespace tubescope
