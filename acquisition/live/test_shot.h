// A test shot before a live test starts (the console's go/no-go): every rig camera is
// opened with the rig's acquisition settings, triggered and read (three times, for the
// skew's median), and closed again; nothing is written to the record. The images give exposure and
// focus, the buffers' arrival times the sync skew.
#pragma once

#include <opencv2/core/mat.hpp>

#include <map>
#include <string>

#include "acquisition/live/shot_recorder.h"
#include "core/record/rig.h"

namespace tubescope {

struct TestShot {
  std::map<std::string, cv::Mat> images;       // camera id -> its image, for those that answered
  std::map<std::string, std::string> failures;  // camera id -> why it gave no image
  double skew_ms = 0.;  // spread of the images' arrival times (live: the median of 3 shots)
};

// Never throws for a camera fault: the camera is listed in `failures` with the reason.
TestShot TakeTestShot(const Rig& rig, const CameraFactory& factory);

}  // namespace tubescope
