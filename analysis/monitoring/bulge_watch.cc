#include "analysis/monitoring/bulge_watch.h"

#include <fmt/core.h>

#include <vector>

namespace tubescope {

BulgeWatch::BulgeWatch(int baseline_frames, const LocalBulgeOptions& options)
    : baseline_frames_(baseline_frames), options_(options) {
  options_.Check();
}

BulgeWatch::Observation BulgeWatch::Observe(int frame, const TriangleMesh& mesh) {
  Observation out;
  out.bulge = MeasureLocalBulge(mesh, reference_, options_);
  if (!reference_ && out.bulge.ok) reference_ = out.bulge.profile;
  out.bulge.profile = {};  // the series keeps what the band needs, not every frame's shape
  series_[frame] = out.bulge;
  std::vector<int> frames;
  std::vector<LocalBulge> bulges;
  for (const auto& [f, b] : series_) frames.push_back(f), bulges.push_back(b);
  const BulgeBand band = FindBulgeBand(bulges, baseline_frames_, options_.noise_k);
  out.beyond = band.Beyond(out.bulge);
  if (raised_) return out;
  if (const auto onset = FindBulgeOnset(frames, bulges, band)) {
    raised_ = true;
    const LocalBulge& b = bulges[onset->index];
    out.onset_frame = onset->frame;
    out.message = fmt::format(
        "bulge onset at frame {}: {:.2f} mm at {:.0f} mm, {:.0f} deg, beyond the noise band "
        "({:.2f} mm) on two frames in a row",
        onset->frame, b.amplitude_mm, b.height_mm, b.angle_deg, band.Upper(b));
  }
  return out;
}

}  // namespace tubescope
