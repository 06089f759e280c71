// `tubescope acquire-calibration`: calibration views captured live. Each capture
// triggers the pair's two cameras (or every camera for the world view), detects the board in
// each image at once and keeps the view only when every camera sees the whole board, written
// as calibration/stereo/<PAIR>/<NNN>_<CAM>.png (NNN after the views already there) or
// calibration/world/<CAM>.png. After each capture the coverage is reported: the share of an
// 8 x 6 grid over each camera's image that the board's points have reached over all the
// pair's views (those already on disk included), so the technician knows where to hold the
// board next and when there are enough views.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "acquisition/live/shot_recorder.h"
#include "core/util/options.h"
#include "core/util/stop_flag.h"

namespace tubescope {

struct CalibrationCaptureOptions {
  std::string pair;                     // a stereo pair id from rig.yaml, or "world"
  int count = 0;                        // captures (kept or not); 0 = until stopped
  double interval_s = 0.;  // between captures; 0 = when CaptureCalibrationViews' wait_for_user
                           // returns
  int enough_views = 12;         // advice thresholds
  double enough_coverage = 0.6;  // per camera, share of the 8 x 6 grid

  void Check() const;  // throws OptionError naming the field
};

struct CaptureResult {
  int capture = 0;
  bool ok = false;                         // kept for the calibration
  std::string message;                     // why not, when !ok
  int views = 0;                           // views of the pair now on disk
  std::map<std::string, double> coverage;  // camera -> share of grid cells reached
  std::string advice;
};

struct CalibrationCaptureSummary {
  int captures = 0, kept = 0, views = 0;
  std::map<std::string, double> coverage;
  bool enough = false;
};

// `wait_for_user` (with interval_s 0): called before each capture, e.g. "press Enter"; false
// finishes. `stop` (e.g. set by SIGINT): no capture after the current one.
CalibrationCaptureSummary CaptureCalibrationViews(
    const std::filesystem::path& record_dir, const CameraFactory& factory,
    const CalibrationCaptureOptions& options,
    const std::function<void(const CaptureResult&)>& on_capture = {},
    const std::function<bool()>& wait_for_user = {}, StopFlag stop = {});

}  // namespace tubescope
