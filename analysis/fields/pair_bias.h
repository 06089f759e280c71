// The bias between two stereo pairs' surfaces where their material points overlap (docs/
// tracking.md, "The measurement report"): in one frame's field, each point of one pair whose
// reference place has points of the other pair within kPairBiasNeighbourMm is compared with
// them; the mean of its distance from the reference axis minus theirs, with each pair's points
// as measured (after the stagger correction) and with the correction taken back out (before).
// Only a two-pair rig can give it; it says nothing where the pairs' views do not overlap.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "analysis/fields/frame_field.h"

namespace tubescope {

// Points of the other pair within this distance on the reference surface are a point's
// neighbours (mm): a little over half the grid spacing, so each point meets two to four.
constexpr double kPairBiasNeighbourMm = 6.;

struct PairBiasRow {
  int frame = 0;
  std::string pair, other;  // `pair`'s surface against `other`'s
  int points = 0;           // `pair`'s followed points with at least two neighbours of `other`
  // Mean radial offset of `pair`'s surface outside `other`'s (mm; NaN without points): as
  // measured, and with each pair's stagger shift of the frame taken back out of its points.
  double after_mm = 0., before_mm = 0.;
  double after_sd_mm = 0.;  // the offsets' standard deviation about that mean (mm)
};

// Per pair index (`pair_ids`' order), the stagger shift `field` applied to its points (world
// x, z), turned into the specimen frame by `R_specimen_world`; a field file that does not hold
// them applied each frame's own estimates, `estimated`.
std::vector<Eigen::Vector3d> AppliedShiftsSpecimen(const FrameField& field,
                                                   const std::vector<std::string>& pair_ids,
                                                   const Eigen::Matrix3d& R_specimen_world,
                                                   const PairShifts& estimated);

// Every pair against every earlier pair that overlaps it. `pair_ids`: the rig's pair ids by
// index; `shift_specimen`: per pair index the stagger shift applied to its points in this frame
// (specimen frame of the reference, mm; zero for the pair the others are moved onto, and for
// pairs past its end).
std::vector<PairBiasRow> MeasurePairBias(const FrameField& field,
                                         const std::vector<std::string>& pair_ids,
                                         const std::vector<Eigen::Vector3d>& shift_specimen);

}  // namespace tubescope
