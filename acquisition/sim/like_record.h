// Simulated rigs like a recorded one: the record's calibrated cameras (intrinsics, image size,
// poses) around a specimen of its nominal diameter, height and sections, standing where the
// record's specimen stands, so that what the simulator renders is seen as the record's cameras
// see their tube. `train-stagger --like` trains a stagger model on draws of it
// (docs/stagger-learned.md).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>

#include "acquisition/sim/sim_config.h"
#include "calibration/calibration.h"
#include "core/record/rig.h"

namespace tubescope::sim {

// The specimen's axis in the record's world (e.g. a processed frame's fitted cylinder): a
// point on it and its direction (mm, unit).
struct RecordAxis {
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_world = Eigen::Vector3d::UnitY();
};

// The simulator's rig like `rig` + `calibration`: every camera of the rig's pairs (two a pair,
// in rig order), the specimen's axis at `axis` (default: through base_point_world along
// up_world; its tilt from up_world kept in size, not in direction), the base plane and the
// lasers as rig.yaml says, all moved rigidly into the simulator's world (the lasers along x, up
// along -y). No calibration views (the records are
// processed with their exact calibration), no disturbance, no deformation: DrawLikeRecord
// draws those. Throws Error naming the camera or key that the calibration or rig lacks.
SimConfig LikeRecord(const Rig& rig, const Calibration& calibration,
                     const std::optional<RecordAxis>& axis = std::nullopt);

// One seeded draw of a test on that rig, `frames` frames long: the tube's mill tolerance,
// ovality, bulge (size, height, angle), sway and tilt; image noise, blur, vignetting, exposure
// and the speckle for the rig's pixel scale; pair B knocked by 1-6 mm horizontally from a
// drawn frame on (no knock with one frame). The cameras and the specimen's size stay `like`'s.
SimConfig DrawLikeRecord(const SimConfig& like, std::uint64_t seed, int frames);

}  // namespace tubescope::sim
