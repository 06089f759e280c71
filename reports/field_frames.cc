#include "reports/field_frames.h"

#include <map>

#include "analysis/results/field_store.h"
#include "core/database/run_store.h"
#include "core/util/error.h"

namespace tubescope {

FieldFrames::FieldFrames(const TestRecord& record, Database& db) {
  std::map<int, double> time;
  for (const FrameRow& f : RunStore(db).Frames()) time[f.frame] = f.timestamp_s;
  for (const FieldFrameRow& r : FieldStore(db).Frames()) {
    frames_.push_back({r.frame, r.reference_frame, time[r.frame], record.ResultPath(r.path)});
  }
  if (frames_.empty()) {
    throw Error(record.root().string() +
                ": no frame has a displacement and strain field; run `tubescope process` (the "
                "fields are made unless --no-fields)");
  }
}

}  // namespace tubescope
