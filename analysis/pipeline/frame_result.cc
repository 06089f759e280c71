#include "analysis/pipeline/frame_result.h"

namespace tubescope {

std::vector<Measurement> FrameMeasurements(int frame, const FrameResult& out) {
  std::vector<Measurement> m;
  for (const MethodResult* mo : {&out.uncorrected, &out.corrected}) {
    for (const Section& s : mo->sections) {
      if (s.mesh_width_mm) {
        m.push_back({frame, s.height_mm, *s.mesh_width_mm, mo->method, Estimator::kMesh,
                     mo->cylinder.rms_mm, s.mesh_sigma, s.mesh_flag});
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
