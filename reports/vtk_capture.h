// Private to reports/ .cc files: the rendered image of a VTK window as an OpenCV BGR image.
#pragma once

#include <opencv2/core/mat.hpp>

class vtkRenderWindow;

namespace tubescope::internal {

// Renders `window` and reads its back buffer (top row first, BGR).
cv::Mat CaptureWindow(vtkRenderWindow* window);

}  // namespace tubescope::internal
