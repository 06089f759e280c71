#include "analysis/monitoring/rig_drift.h"

#include <fmt/core.h>

namespace tubescope {

std::vector<DriftAlarm> DriftWatch::Observe(int frame, const std::string& pair,
                                            const Eigen::Vector2d& shift) {
  std::vector<DriftAlarm> alarms;
  std::map<int, Eigen::Vector2d>& seen = seen_[pair];
  const auto earlier = seen.lower_bound(frame);
  if (earlier != seen.begin()) {
    const auto& [previous_frame, previous] = *std::prev(earlier);
    const double jump = (shift - previous).norm();
    if (jump > alarm_mm_) {
      alarms.push_back({pair, frame, true,
                        fmt::format("pair {} jumped {:.2f} mm between frames {} and {} "
                                    "(threshold {:g} mm): it was knocked or its mount slipped",
                                    pair, jump, previous_frame, frame, alarm_mm_)});
    }
  }
  seen[frame] = shift;
  const double moved = shift.norm();
  bool& raised = moved_[pair];
  if (moved > alarm_mm_ && !raised) {
    raised = true;
    alarms.push_back({pair, frame, true,
                      fmt::format("pair {} has moved {:.2f} mm since calibration at frame {} "
                                  "(threshold {:g} mm): the stagger correction compensates; "
                                  "check the mount",
                                  pair, moved, frame, alarm_mm_)});
  } else if (moved <= alarm_mm_ && raised) {
    raised = false;
    alarms.push_back({pair, frame, false,
                      fmt::format("pair {} is back within {:g} mm of its calibrated place at "
                                  "frame {} ({:.2f} mm)",
                                  pair, alarm_mm_, frame, moved)});
  }
  return alarms;
}

}  // namespace tubescope
