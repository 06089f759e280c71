// The frames of a record that have a field (FieldStore), with their timestamps and files, for
// the exports and the report.
#pragma once

#include <filesystem>
#include <vector>

#include "analysis/fields/frame_field.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {

struct FieldFrameRef {
  int frame = 0;
  int reference_frame = 0;
  double timestamp_s = 0.;
  std::filesystem::path file;
};

class FieldFrames {
 public:
  // Throws Error naming the record when no frame has a field.
  FieldFrames(const TestRecord& record, Database& db);
  const std::vector<FieldFrameRef>& frames() const { return frames_; }
  // ReadFieldFile of the frame's file (InputError naming it).
  FrameField Load(const FieldFrameRef& f) const { return ReadFieldFile(f.file); }

 private:
  std::vector<FieldFrameRef> frames_;
};

}  // namespace tubescope
