#include "reports/vtk_capture.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tubescope::internal {

cv::Mat CaptureWindow(vtkRenderWindow* window) {
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  cv::Mat rgb(dims[1], dims[0], CV_8UC3, img->GetScalarPointer());
  cv::Mat out;
  cv::flip(rgb, out, 0);  // VTK's origin is bottom-left
  cv::cvtColor(out, out, cv::COLOR_RGB2BGR);
  return out;
}

}  // namespace tubescope::internal
