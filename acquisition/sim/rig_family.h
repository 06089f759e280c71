// The validation family: whole rigs drawn from seeded ranges (docs/simulator.md "Drawn rigs"),
// so that accuracy and uncertainty are measured on many rigs rather than the presets they were
// tuned on. Each seed gives one rig: its cameras (sensor size, lens, distortion, pose), boards,
// specimen (diameter, sections, ovality, bulge, sway, base point), image quality (noise, blur,
// vignetting) and the pair knocked mid-test. Same seed, same rig, on every machine.
#pragma once

#include <cstdint>
#include <string>

#include "acquisition/sim/sim_config.h"

namespace tubescope::sim {

// The rig of `seed` (preset "drawn"), `frames` frames long.
SimConfig DrawnRig(std::uint64_t seed, int frames = 6);

// One line naming what the draw chose (sensor, px/mm, diameter, azimuth, baseline, k1, board,
// bulge, base point offset, shift), for the benches' per-rig tables.
std::string DrawnRigSummary(const SimConfig& config);

}  // namespace tubescope::sim
