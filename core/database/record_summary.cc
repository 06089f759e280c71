#include "core/database/record_summary.h"

namespace tubescope {

RecordSummary Summarize(const TestRecord& record) {
  RecordSummary s;
  s.root = record.root();
  const Rig& rig = record.rig();
  for (const StereoPair& p : rig.pairs) {
    PairSummary ps{p.id, rig.cameras[p.left].id, rig.cameras[p.right].id};
    for (const StereoView& v : record.StereoViews(p.id)) {
      (v.missing.empty() ? ps.views_complete : ps.views_incomplete)++;
    }
    s.pairs.push_back(ps);
  }
  const auto world = record.WorldViews();
  for (const Camera& c : rig.cameras) {
    (world.count(c.id) ? s.world_present : s.world_missing).push_back(c.id);
  }
  for (const FrameEntry& f : record.Frames()) {
    ++s.frames_indexed;
    if (f.missing.empty()) {
      ++s.frames_complete;
    } else {
      s.frames_missing_images.push_back(f.frame);
    }
  }
  s.unindexed_frame_dirs = record.UnindexedFrameDirs();
  if (auto laser = record.LaserReadings()) s.laser_readings = static_cast<int>(laser->size());
  std::error_code ec;
  s.calibration_yaml = std::filesystem::exists(record.calibration_yaml_path(), ec);
  s.database = Database::Inspect(record.database_path());
  return s;
}

}  // namespace tubescope
