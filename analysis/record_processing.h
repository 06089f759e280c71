// `tubescope process`: every frame of a record through the per-frame pipeline, with the
// results committed to the store one frame at a time (one transaction each), so a killed run
// loses at most the frames in flight and the next run resumes. A frame that cannot be
// measured is marked failed with the reason and the others go on.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/frame_pipeline.h"
#include "core/progress.h"
#include "core/store.h"
#include "core/test_record.h"

namespace tubescope {

struct ProcessOptions {
  PipelineOptions pipeline;
  std::optional<int> first_frame, last_frame;  // inclusive range (--frames A:B)
  int jobs = 2;           // frames at once (each frame also uses 2 threads); 2 measured best
  bool force = false;     // redo frames already done
  bool save_mesh = true;  // results/meshes/NNNNNN.ply (corrected, specimen frame)
};

struct ProcessSummary {
  int frames_in_range = 0;
  int processed = 0;                                  // done in this run
  int skipped = 0;                                    // done before, left alone
  std::vector<std::pair<int, std::string>> failures;  // frame, reason (this run)
  std::vector<std::string> warnings;                  // "frame N: ..."
  double seconds = 0.;
  std::vector<StageTiming> mean_timings;  // per stage, over the frames processed
};

// Options as JSON, stored with the run (provenance).
std::string OptionsJson(const ProcessOptions& options);

// Throws Error when the record has no calibration (results/calibration.yaml) or index.
ProcessSummary ProcessRecord(const TestRecord& record, Store& store, std::int64_t run_id,
                             const ProcessOptions& options, const ProgressCallback& progress = {});

// Relative path (inside results/) of a frame's mesh.
std::string MeshPath(int frame);

}  // namespace tubescope
