// Test helper: stagger estimate on a rendered frame with the exact pre-disturbance calibration.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>

#include "acquisition/sim/render.h"
#include "analysis/cloud/cloud_filters.h"
#include "analysis/pipeline/frame_pipeline.h"
#include "analysis/stagger/stagger_correction.h"

#include "acquisition/sim/true_calibration.h"
#include "analysis/stereo/stereo_reconstruction.h"

namespace tubescope::testing {

inline StaggerResult Estimate(const sim::SimRig& rig, int frame) {
  const Calibration cal = sim::TrueCalibration(rig);
  const sim::Scene scene = rig.FrameScene(frame);
  const auto cams = rig.CamerasAt(frame);  // where the cameras really are
  std::vector<PairCloud> clouds;
  for (const StereoPair& p : rig.rig().pairs) {
    cv::Mat img[2];
    for (int side = 0; side < 2; ++side) {
      const sim::SimCamera& cam = cams[side == 0 ? p.left : p.right];
      sim::RenderOptions o;
      o.noise_key = 900 + 10 * frame + (side == 0 ? p.left : p.right);
      img[side] = sim::Render(scene, cam, sim::RayGrid(cam.intrinsics, 2), o);
    }
    const PairCalibration& pc = *cal.Pair(p.id);
    clouds.push_back(ReconstructPair(img[0], img[1], *cal.Camera(pc.left), *cal.Camera(pc.right),
                                     pc, rig.rig().specimen.roi_world));
  }
  // Pipeline order: filters (stage 2, as the pipeline sets them for each cloud) before the
  // stagger correction (stage 4).
  const FilterResult a = FilterCloud(clouds[0].points, PairFilterOptions({}, clouds[0]));
  const FilterResult b = FilterCloud(clouds[1].points, PairFilterOptions({}, clouds[1]));
  std::printf("filtered: A %zu -> %zu -> %zu, B %zu -> %zu -> %zu\n", a.input, a.after_voxel,
              a.after_sor, b.input, b.after_voxel, b.after_sor);
  return EstimateStagger(a.points, b.points, rig.rig().specimen.base_point_world,
                         rig.rig().specimen.up_world);
}

// Returns the error (mm) of the estimated P_M against the true shift, printing both.
inline double ShiftError(const std::string& preset, int frame) {
  const sim::SimRig rig(sim::Preset(preset));
  const StaggerResult r = Estimate(rig, frame);
  EXPECT_TRUE(r.ok) << r.message;
  const Eigen::Vector3d truth = rig.ShiftAt(frame, "cam2");  // P_M = +shift (docs/simulator.md)
  const Eigen::Vector3d err = r.shift - Eigen::Vector3d(truth.x(), 0., truth.z());
  std::printf(
      "%s frame %d: true shift [%.2f, %.2f] mm, estimated [%.3f, %.3f, %.3f] mm, "
      "error %.3f mm, %d slices, rms %.3f mm\n",
      preset.c_str(), frame, truth.x(), truth.z(), r.shift.x(), r.shift.y(), r.shift.z(),
      err.norm(), r.slices_used, r.rms_mm);
  EXPECT_GE(r.slices_used, 10);
  return r.ok ? err.norm() : 1e9;
}

}  // namespace tubescope::testing
