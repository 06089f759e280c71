#include "analysis/pipeline/frame_output.h"

namespace tubescope {

std::vector<Measurement> FrameMeasurements(int frame, const FrameOutput& out) {
  std::vector<Measurement> m;
  for (const MethodOutput* mo : {&out.uncorrected, &out.corrected}) {
    for (const Section& s : mo->sections) {
      if (s.mesh_width_mm) {
        m.push_back({frame, s.height_mm, *s.mesh_width_mm, mo->method, Estimator::kMesh,
                     mo->cylinder.rms_mm, s.mesh_sigma});
      }
      if (s.fit_diameter_mm) {
        m.push_back({frame, s.height_mm, *s.fit_diameter_mm, mo->method, Estimator::kFit,
                     s.fit_rms_mm, s.fit_sigma});
      }
    }
  }
  return m;
}

}  // namespace tubescope
