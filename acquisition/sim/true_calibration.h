// The simulated rig's exact calibration (true intrinsics, poses before any disturbance, and
// OpenCV's rectification of every pair), in the format `tubescope calibrate` writes. Lets
// processing be tested without calibration error; SimulateRecord writes it to
// <truth>/calibration.yaml.
#pragma once

#include "acquisition/sim/sim_rig.h"
#include "calibration/calibration.h"

namespace tubescope::sim {

Calibration TrueCalibration(const SimRig& rig);

}  // namespace tubescope::sim
