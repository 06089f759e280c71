// SIGINT / SIGTERM for the long commands (acquire, monitor, process): the first signal asks
// the work to stop cleanly (after the current shot or frame), a second one kills at once.
#pragma once

#include <atomic>

namespace tubescope::app {

// Set by the first SIGINT or SIGTERM while a StopOnSignal is alive.
extern std::atomic<bool> g_stop;

class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
};

}  // namespace tubescope::app
