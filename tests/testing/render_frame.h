// Test helper: the images of every camera of a simulated frame, rendered where the cameras
// really are at that frame (a shifted pair moved), keyed by camera id.
#pragma once

#include <map>
#include <opencv2/core/mat.hpp>
#include <string>

#include "acquisition/sim/render.h"
#include "acquisition/sim/sim_rig.h"

namespace tubescope::testing {

inline std::map<std::string, cv::Mat> RenderFrame(const sim::SimRig& rig, int frame,
                                                  std::uint64_t noise_base = 900) {
  const sim::Scene scene = rig.FrameScene(frame);
  const auto cams = rig.CamerasAt(frame);
  std::map<std::string, cv::Mat> images;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    sim::RenderOptions o;
    o.noise_key = noise_base + 10 * frame + i;
    images[cams[i].id] = sim::Render(scene, cams[i], sim::RayGrid(cams[i].intrinsics, 2), o);
  }
  return images;
}

}  // namespace tubescope::testing
