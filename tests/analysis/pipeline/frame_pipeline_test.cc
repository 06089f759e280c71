// The whole per-frame pipeline on rendered frames with the exact (pre-disturbance)
// calibration, against the simulator's true section widths.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "acquisition/sim/true_calibration.h"
#include "analysis/pipeline/frame_pipeline.h"
#include "tests/testing/render_frame.h"

namespace tubescope {
namespace {

struct Case {
  sim::SimRig rig;
  FrameResult out;
};

Case RunPipeline(const std::string& preset, int frame) {
  Case c{sim::SimRig(sim::Preset(preset)), {}};
  const PreparedCalibration cal(sim::TrueCalibration(c.rig), c.rig.rig());
  c.out = ProcessFrame(testing::RenderFrame(c.rig, frame), cal, c.rig.rig());
  const sim::Specimen truth = c.rig.SpecimenAt(frame);
  for (const StageTiming& t : c.out.timings)
    std::printf("  %-24s %.3f s\n", t.stage.c_str(), t.seconds);
  for (const MethodResult* m : {&c.out.uncorrected, &c.out.corrected}) {
    std::printf("%s %s frame %d: cylinder r %.3f rms %.3f, mesh %zu faces (%s)\n", preset.c_str(),
                ToString(m->method).c_str(), frame, m->cylinder.radius_mm, m->cylinder.rms_mm,
                m->mesh.mesh.faces.size(), m->mesh.message.c_str());
    for (const Section& s : m->sections) {
      std::printf("  h %5.0f truth %.3f mesh %.3f fit %.3f (rms %.3f, %zu pts) %s\n", s.height_mm,
                  truth.WidthAlongX(s.height_mm), s.mesh_width_mm.value_or(NAN),
                  s.fit_diameter_mm.value_or(NAN), s.fit_rms_mm, s.slab_points, s.note.c_str());
    }
  }
  return c;
}

TEST(FramePipeline, ShiftedFrameMeetsTheDiameterBar) {
  const Case c = RunPipeline("default", 8);
  const sim::Specimen truth = c.rig.SpecimenAt(8);
  ASSERT_EQ(c.out.corrected.sections.size(), c.rig.rig().specimen.sections_mm.size());
  for (const Section& s : c.out.corrected.sections) {
    ASSERT_TRUE(s.mesh_width_mm) << s.note;
    EXPECT_NEAR(*s.mesh_width_mm, truth.WidthAlongX(s.height_mm), 1.0) << s.height_mm;
  }
}

}  // namespace
}  // namespace tubescope
