// The stagger shift a frame's field applies to each pair's points (docs/tracking.md, "The
// stagger shift in the fields"). A pair's cameras move only when the rig is knocked, while each
// frame's own stagger estimate scatters by a few hundredths of a millimetre; applied as it is,
// that scatter would be a rigid displacement of every point of the pair. So while a frame's
// estimate stays within the hold distance of the shift applied before, the rig is taken as
// unmoved: at the reference's shift the same shift is kept (a displacement since the reference
// carries no stagger error at all), after a move the mean of the frames since that move.
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

#include "core/record/measurement.h"

namespace tubescope {

// Per pair id, a world translation (x, z; mm) of a stagger correction (pairs not listed: none).
using PairShifts = std::map<std::string, Eigen::Vector2d>;

// The shift a field applied to one pair's points, and the run of frames it holds over.
struct AppliedShift {
  std::string pair;
  double x_mm = 0., z_mm = 0.;  // world translation applied (mm)
  int since_frame = 0;          // the first frame of the hold (the reference: held at its shift)
  int frames = 1;               // frames in the hold so far, this one included
};

// The shifts frame `frame` applies, from its own estimates and those the previous frame of its
// tracking sequence applied (`previous`; empty at the reference frame). A pair whose estimate
// is more than `hold_mm` from its previous shift (or that had none) starts a new hold at its own
// estimate; within it, a hold that began at `reference_frame` keeps its shift, any other
// applies the mean of its frames' estimates. hold_mm 0: every frame its own estimate. Pairs
// without an estimate apply none.
std::vector<AppliedShift> HoldShifts(const PairShifts& estimated, int frame,
                                     const std::vector<AppliedShift>& previous, int reference_frame,
                                     double hold_mm);

// A frame's stored stagger rows by pair id (each row's world x, z): the frame's own estimates.
PairShifts EstimatedShifts(const std::vector<Stagger>& rows);

// The translations of `applied` by pair id.
PairShifts ShiftsOf(const std::vector<AppliedShift>& applied);

}  // namespace tubescope
