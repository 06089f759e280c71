// Where each point's IC-GN starts in a frame (CameraTracks::Next). A motion between frames
// beyond IC-GN's reach (a few pixels) would lose whole regions from their last warps, and
// searching every point's window costs several times its matching. So:
// 1. pilots, one point per square cell of the reference image, start from their last warps
//    (and are searched for where that fails);
// 2. every other point starts from its last warp moved as the followed pilots near it moved
//    since theirs;
// 3. the points still not followed are found again in rounds: each starts where its followed
//    neighbours' warps put it; where a region has no followed point left, one point per cell
//    is searched for, and the next round starts its neighbours from it. A point whose
//    neighbours' start fails is searched for too, so no point is given up unsearched.
// Deterministic in any thread order: each step reads only the results of the steps before.
#pragma once

#include <cstddef>
#include <vector>

#include "analysis/tracking/subset_tracker.h"

namespace tubescope {

struct StartCounts {
  int pilots = 0;           // points started from their own last warp
  int from_neighbours = 0;  // points started again from their neighbours' warps (step 3)
  int searched = 0;         // points searched for
};

// Tracks the points with `follow` set into `points` (one per reference subset), each one's
// iterations over all its attempts; `seeds` the last warps.
StartCounts TrackFromStarts(const SubsetTracker& tracker, const ReferenceSubsets& reference,
                            const std::vector<SubsetWarp>& seeds, const std::vector<bool>& follow,
                            int search_px, std::vector<TrackedPoint>& points);

}  // namespace tubescope
