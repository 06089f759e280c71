// Sections perpendicular to the specimen's axis at rest: a section's height stays where the
// lasers are while the column sways, also with the base point off the axis.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "acquisition/sim/sim_config.h"
#include "acquisition/sim/sim_rig.h"
#include "analysis/pipeline/measure_clouds.h"

namespace tubescope {
namespace {

// The simulator's surface of `frame` sampled every 0.5° around and 1 mm along, noise-free
// (what both pairs together would see, all round).
std::vector<Eigen::Vector3f> SurfaceOf(const sim::SimRig& rig, int frame) {
  const sim::Specimen s = *rig.FrameScene(frame).specimen;
  std::vector<Eigen::Vector3f> out;
  for (double h = 20.; h <= 700.; h += 1.) {
    for (int k = 0; k < 720; ++k) out.push_back(s.SurfacePoint(k * M_PI / 360., h).cast<float>());
  }
  return out;
}

MethodResult Measure(const sim::SimRig& rig, int frame, const std::optional<Eigen::Vector3d>& rest) {
  MethodResult m;
  std::vector<StageTiming> timings;
  MeasureMethod(m, SurfaceOf(rig, frame), rig.rig(), PipelineOptions{}, true, "test", timings, {},
                std::nullopt, rest);
  return m;
}

TEST(SectionAxis, SectionHeightsStayPutWhileTheColumnSways) {
  // A column swaying 20 mm at the top, its base point 130 mm off the axis along the sway, a
  // 9 mm ring bulge (a local buckle) whose flank crosses the lower section: the straight fit
  // tilts ~0.7°, which moves a per-frame base plane by ~1.7 mm there, ~0.5 mm of width.
  sim::SimConfig c = sim::Preset("default", 3);
  c.base_point_offset_mm = Eigen::Vector2d(130., 0.);
  c.final_deformation.sway_top_mm = 20.;
  c.final_deformation.bulge_amplitude_mm = 9.;
  c.final_deformation.bulge_angle_rad = 0.;
  c.final_deformation.bulge_ring = 1.;
  c.final_deformation.bulge_height_mm = c.sections_mm.front() + 35.;
  c.final_deformation.bulge_sigma_mm = 35.;
  const sim::SimRig rig(c);
  const int last = c.frames - 1;
  const sim::Specimen truth = *rig.FrameScene(last).specimen;
  const Eigen::Vector3d rest = Measure(rig, 0, std::nullopt).frame.y_world;
  const MethodResult per_frame = Measure(rig, last, std::nullopt);
  const MethodResult at_rest = Measure(rig, last, rest);
  ASSERT_EQ(at_rest.sections.size(), c.sections_mm.size());
  for (std::size_t i = 0; i < c.sections_mm.size(); ++i) {
    const double h = c.sections_mm[i], D = truth.WidthAlongX(h);
    const Section& a = at_rest.sections[i];
    const Section& f = per_frame.sections[i];
    ASSERT_TRUE(a.mesh_width_mm && a.fit_diameter_mm && f.mesh_width_mm) << a.note << f.note;
    std::printf("h %.0f mm: true %.3f mm; at rest: mesh %+.3f fit %+.3f; per frame: mesh %+.3f\n",
                h, D, *a.mesh_width_mm - D, *a.fit_diameter_mm - D, *f.mesh_width_mm - D);
    EXPECT_TRUE(a.from_specimen.has_value());
    EXPECT_NEAR(*a.mesh_width_mm, D, 0.05) << h;
    if (i == 0) {  // on the bulge's flank the per-frame height is off by millimetres
      EXPECT_GT(std::abs(*f.mesh_width_mm - D), 0.2) << h;
    }
  }
}

// A frame cut across an axis at rest that is its own (the same images served again, as the
// live path does with a still column): the same widths as cut across its own axis. The height
// field puts mesh vertices on the laser line and rows at the section heights, and the section
// frame, a rounding off the specimen frame, nudges them by ~1e-6 mm either way; the width must
// not depend on which side they fell.
TEST(SectionAxis, AnAxisAtRestEqualToTheFramesOwnGivesTheSameWidths) {
  const sim::SimRig rig(sim::Preset("default", 3));
  const MethodResult own = Measure(rig, 0, std::nullopt);
  const MethodResult at_rest = Measure(rig, 0, own.frame.y_world);
  ASSERT_EQ(own.sections.size(), at_rest.sections.size());
  for (std::size_t i = 0; i < own.sections.size(); ++i) {
    ASSERT_TRUE(own.sections[i].mesh_width_mm) << own.sections[i].note;
    ASSERT_TRUE(at_rest.sections[i].mesh_width_mm) << at_rest.sections[i].note;
    EXPECT_NEAR(*at_rest.sections[i].mesh_width_mm, *own.sections[i].mesh_width_mm, 1e-3);
  }
}

}  // namespace
}  // namespace tubescope
