#include "analysis/fields/stagger_hold.h"

#include <algorithm>

namespace tubescope {

std::vector<AppliedShift> HoldShifts(const PairShifts& estimated, int frame,
                                     const std::vector<AppliedShift>& previous, int reference_frame,
                                     double hold_mm) {
  std::vector<AppliedShift> out;
  for (const auto& [pair, est] : estimated) {
    const auto before = std::find_if(previous.begin(), previous.end(),
                                     [&](const AppliedShift& a) { return a.pair == pair; });
    AppliedShift a{pair, est.x(), est.y(), frame, 1};
    if (before != previous.end() && hold_mm > 0. &&
        (est - Eigen::Vector2d(before->x_mm, before->z_mm)).norm() <= hold_mm) {
      a = *before;
      a.frames = before->frames + 1;
      if (a.since_frame != reference_frame) {
        a.x_mm += (est.x() - a.x_mm) / a.frames;
        a.z_mm += (est.y() - a.z_mm) / a.frames;
      }
    }
    out.push_back(a);
  }
  return out;
}

PairShifts EstimatedShifts(const std::vector<Stagger>& rows) {
  PairShifts out;
  for (const Stagger& s : rows) out[s.pair] = {s.px_mm, s.pz_mm};
  return out;
}

PairShifts ShiftsOf(const std::vector<AppliedShift>& applied) {
  PairShifts out;
  for (const AppliedShift& a : applied) out[a.pair] = {a.x_mm, a.z_mm};
  return out;
}

}  // namespace tubescope
