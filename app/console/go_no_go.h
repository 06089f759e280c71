// The console's go/no-go list before the first shot: calibration and its
// verdict, every rig camera found, exposure, focus, sync skew of a test shot, disk space for
// the planned shots, the world-board residual. Each item is green, amber or red with its
// reason; Start is allowed only when nothing is red (or with an override, which the console
// logs with the operator's reason). No Qt here; thresholds in docs/console.md.
#pragma once

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "acquisition/live/camera_source.h"
#include "acquisition/live/test_shot.h"
#include "core/record/rig.h"

namespace tubescope::console {

enum class Light { kGreen, kAmber, kRed };
std::string ToString(Light l);  // "green", "amber", "red"

struct GoNoGoItem {
  std::string name;  // "calibration", "cameras", "exposure", "focus", "sync skew", ...
  Light light = Light::kGreen;
  std::string reason;
};

// Exposure and focus figures of one camera image (Mono8 or Mono16).
struct ImageFigures {
  double saturated_share = 0.;  // pixels at the format's maximum
  double mean = 0.;             // mean grey level, 0-255 scale
  double focus = 0.;            // variance of the Laplacian, 0-255 scale (higher = sharper)
};
ImageFigures MeasureImage(const cv::Mat& image);
// A copy for display (BGR, at most max_width wide) with the saturated pixels painted red.
cv::Mat SaturationOverlay(const cv::Mat& image, int max_width);

struct GoNoGoThresholds {
  double saturated_amber = 0.001, saturated_red = 0.02;  // share of saturated pixels
  double dark_mean = 20.;    // below: under-exposed (amber)
  double focus_amber = 20.;  // below: blurred or blank view (amber)
  double disk_margin = 2.;   // free space below margin x the planned need: amber
};

struct GoNoGoInputs {
  // Cameras on the network (live mode); nullopt where another process owns the cameras.
  std::optional<std::vector<CameraInfo>> discovered;
  // A test shot (live), or the record's latest shot's images (follow / record mode).
  std::optional<TestShot> shot;
  int planned_shots = 1000;
};

std::vector<GoNoGoItem> EvaluateGoNoGo(const std::filesystem::path& record_dir, const Rig& rig,
                                       const GoNoGoInputs& in, const GoNoGoThresholds& t = {});
bool StartAllowed(const std::vector<GoNoGoItem>& items);  // nothing red

}  // namespace tubescope::console
