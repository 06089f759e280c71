// Two point clouds in one picture (the registration result: scan and aligned design), VTK
// offscreen, each in its own colour, oblique view of both. Needs an X display (xvfb-run).
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace tubescope {

struct CloudLayer {
  std::vector<Eigen::Vector3f> points;
  unsigned char rgb[3] = {0, 0, 0};
  std::string name;
};

// BGR image with a legend (layer names in their colours).
cv::Mat RenderClouds(const std::vector<CloudLayer>& layers, int width = 900, int height = 700);

}  // namespace tubescope
