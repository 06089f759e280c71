// Rig drift alarms: each measured shot's stagger shift of every pair
// (its movement against the reference pair since calibration) is watched for
// * a pair that has moved more than `alarm_mm` since calibration: raised when |shift| first
//   exceeds it, cleared (a message too) when it is back within, not repeated meanwhile;
// * a jump: the shift changed by more than `alarm_mm` from the nearest earlier measured shot.
// The live path feeds it shots in the order they are measured (newest first when behind), so
// "earlier" is by frame number among the shots seen so far.
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace tubescope {

struct DriftAlarm {
  std::string pair;
  int frame = 0;
  bool raised = true;  // false: the pair is back within the threshold
  std::string message;
};

class DriftWatch {
 public:
  explicit DriftWatch(double alarm_mm) : alarm_mm_(alarm_mm) {}
  // The measured shift (px, pz in mm) of `pair` at `frame`; returns the alarms it causes.
  std::vector<DriftAlarm> Observe(int frame, const std::string& pair, const Eigen::Vector2d& shift);

 private:
  double alarm_mm_;
  std::map<std::string, std::map<int, Eigen::Vector2d>> seen_;  // pair -> frame -> shift
  std::map<std::string, bool> moved_;                           // pair -> alarm raised
};

}  // namespace tubescope
