// Progress reporting for long work (rendering, calibration, processing).
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace tubescope {

struct Progress {
  std::string stage;      // e.g. "render", "calibrate", "process"
  std::size_t done = 0;   // units finished so far
  std::size_t total = 0;  // 0 when unknown
  std::string message;    // what was just finished, e.g. "frame 12"
};

// Called from the worker thread(s) that make progress; must be thread safe and cheap.
using ProgressCallback = std::function<void(const Progress&)>;

inline void Report(const ProgressCallback& callback, const Progress& progress) {
  if (callback) callback(progress);
}

}  // namespace tubescope
