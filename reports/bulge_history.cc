#include "reports/bulge_history.h"

#include "reports/frame_meshes.h"

#include <algorithm>

namespace tubescope {

const FrameBulge* BulgeHistory::Find(int frame) const {
  for (const FrameBulge& f : frames) {
    if (f.frame == frame) return &f;
  }
  return nullptr;
}

BulgeHistory ComputeBulgeHistory(const TestRecord& record, Database& db,
                                 const LocalBulgeOptions& options,
                                 const std::function<void(int, int)>& progress) {
  BulgeHistory out;
  out.noise_k = options.noise_k;
  const FrameMeshes meshes(record, db);
  const int total = static_cast<int>(meshes.frames().size());
  std::optional<RadiusProfile> reference;  // the first measured frame's
  for (const FrameMeshRef& f : meshes.frames()) {
    // The mesh as process wrote it: in the frame's own specimen frame.
    out.frames.push_back(
        {f.frame, f.timestamp_s, MeasureLocalBulge(LoadPly(f.file), reference, options)});
    if (!reference && out.frames.back().bulge.ok) reference = out.frames.back().bulge.profile;
    if (progress) progress(static_cast<int>(out.frames.size()), total);
  }
  return out;
}

int DefaultBaselineFrames(std::size_t measured_frames) {
  return std::max(3, static_cast<int>(measured_frames / 6));
}

void LocateOnset(BulgeHistory* h, int baseline_frames) {
  std::vector<int> numbers;
  std::vector<LocalBulge> bulges;
  for (const FrameBulge& f : h->frames) numbers.push_back(f.frame), bulges.push_back(f.bulge);
  h->band = FindBulgeBand(bulges, baseline_frames, h->noise_k);
  h->onset = FindBulgeOnset(numbers, bulges, h->band);
}

}  // namespace tubescope
