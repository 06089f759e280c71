// The live path's bulge watch: each processed frame's bulge about the local axis
// against the first watched frame's shape, the noise band once its baseline frames are in, and
// the onset raised once, when a second frame in a row beyond the band confirms it (the same
// rules as export and the report: analysis/monitoring/local_bulge.h). Frames may come out of order
// (the live processor backfills): the series is kept in frame order and judged whole each time.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "analysis/monitoring/local_bulge.h"

namespace tubescope {

class BulgeWatch {
 public:
  explicit BulgeWatch(int baseline_frames = 3, const LocalBulgeOptions& options = {});

  struct Observation {
    LocalBulge bulge;
    bool beyond = false;             // beyond the band (false while the baseline fills)
    std::optional<int> onset_frame;  // set once: the frame the onset was confirmed for
    std::string message;             // the event's text when onset_frame is set
  };
  // `mesh` in the frame's own specimen frame (as process writes it).
  Observation Observe(int frame, const TriangleMesh& mesh);
  bool raised() const { return raised_; }

 private:
  int baseline_frames_;
  LocalBulgeOptions options_;
  std::optional<RadiusProfile> reference_;
  std::map<int, LocalBulge> series_;
  bool raised_ = false;
};

}  // namespace tubescope
