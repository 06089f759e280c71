// A request to stop long work early, set by another thread or a signal handler (SIGINT,
// SIGTERM, the console's Pause): the work polls it between items (shots, frames, captures) and
// finishes the item in hand. A default StopFlag is never set.
#pragma once

#include <atomic>

namespace tubescope {

class StopFlag {
 public:
  StopFlag() = default;
  // `flag` must outlive the work that polls it.
  explicit StopFlag(const std::atomic<bool>& flag) : flag_(&flag) {}
  bool Requested() const { return flag_ != nullptr && flag_->load(); }

 private:
  const std::atomic<bool>* flag_ = nullptr;
};

}  // namespace tubescope
