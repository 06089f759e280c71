#include "acquisition/sim/sim_config.h"

#include <fmt/core.h>

#include <cmath>

#include "acquisition/sim/rig_family.h"
#include "core/util/error.h"
#include "core/util/options_json.h"

namespace tubescope::sim {

void ScaleImages(SimConfig* c, double factor) {
  Intrinsics& in = c->intrinsics;
  in.width = static_cast<int>(std::lround(in.width * factor));
  in.height = static_cast<int>(std::lround(in.height * factor));
  in.fx *= factor;
  in.fy *= factor;
  in.cx = 0.5 * in.width;
  in.cy = 0.5 * in.height;
}

std::vector<std::string> PresetNames() {
  return {"default",   "small-tube",  "large-tube",   "circles-board", "dual-board",
          "disturbed", "undeformed",  "small-lowres", "buckling",      "flaking",
          "demo",      "default-5mp", "drawn"};
}

namespace {
SimConfig NamedPreset(const std::string& name) {
  SimConfig c;
  c.preset = name;
  // The default test: a 203 mm tube, pair B knocked 4 mm across the floor half-way.
  c.shift_from_frame = 6;
  c.shift_mm = Eigen::Vector3d(3.2, 0., -2.4);
  if (name == "default") {
    return c;
  }
  if (name == "small-tube") {
    c.nominal_diameter_mm = 159.;
    c.final_deformation.bulge_amplitude_mm = 6.;
    return c;
  }
  if (name == "large-tube") {
    c.nominal_diameter_mm = 273.;
    c.distance_mm = 1100.;
    c.final_deformation.bulge_amplitude_mm = 9.;
    return c;
  }
  if (name == "circles-board") {
    c.board = Board{BoardType::kCirclesAsymmetric, 4, 11, 15.};
    c.world_board = Board{BoardType::kCirclesAsymmetric, 6, 13, 30.};
    return c;
  }
  if (name == "dual-board") {  // seed 001's fiducial board as the world board
    c.world_board = Board{BoardType::kDualCircles, 4, 11, 25., 0.};
    return c;
  }
  if (name == "disturbed") {
    c.shift_from_frame = 3;
    c.shift_mm = Eigen::Vector3d(6.0, 0., -4.5);
    return c;
  }
  if (name == "undeformed") {
    c.final_deformation = Deformation{0., 110., 35., 1.92, 0.6, 0., 0., 0.};
    c.axial_strain_final = 0.;
    c.shift_from_frame = -1;
    c.shift_mm.setZero();
    return c;
  }
  if (name == "small-lowres") {  // the hard rig: small tube, circle grids, fewer pixels
    c.nominal_diameter_mm = 159.;
    c.final_deformation.bulge_amplitude_mm = 6.;
    c.board = Board{BoardType::kCirclesAsymmetric, 4, 11, 15.};
    c.world_board = Board{BoardType::kCirclesAsymmetric, 6, 13, 30.};
    ScaleImages(&c, 0.75);            // 1200 x 900 px, the same field of view: 1.25 px/mm
    c.render.defocus_sigma_px = 0.7;  // a softer lens (the other presets' is perfect)
    return c;
  }
  if (name == "buckling") {  // No bulge before the 4th cycle, then a growing buckle
    c.bulge_onset_cycle = 4;
    return c;
  }
  if (name == "flaking") {  // the buckling test, its paint flaking off at the bulge
    c.bulge_onset_cycle = 4;
    c.flaking_per_frame = 0.06;
    return c;
  }
  if (name == "default-5mp") {       // the default rig with 5 MP cameras (2448 x 2048 px)
    ScaleImages(&c, 2448. / 1600.);  // the same horizontal field of view: 2.54 px/mm
    c.intrinsics.height = 2048;      // taller sensor: a little more of the tube's height
    c.intrinsics.cy = 1024.;
    c.speckle_scale = 1600. / 2448.;  // the paint's dots as many pixels wide as at 2 MP
    return c;
  }
  if (name == "demo") {  // short record for scripts/demo
    c.frames = 4;
    c.views_per_pair = 8;
    c.shift_from_frame = 2;
    return c;
  }
  std::string known;
  for (const std::string& n : PresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown simulator preset '" + name + "'; expected one of: " + known);
}
}  // namespace

SimConfig Preset(const std::string& name, std::uint64_t seed, int frames) {
  if (name == "drawn") return DrawnRig(seed, frames > 0 ? frames : 6);
  SimConfig c = NamedPreset(name);
  c.seed = seed;
  if (frames > 0) c.frames = frames;
  return c;
}

std::string DescribeConfig(const SimConfig& config) { return options::ToJson(config); }

std::string DescribePreset(const SimConfig& c) {
  auto board = [](const Board& b) {
    return fmt::format("{} {}x{} @ {:g} mm", ToString(b.type), b.cols, b.rows, b.square_mm);
  };
  std::string s;
  s += fmt::format("preset {}: {} frames every {:g} s, seed {}\n", c.preset, c.frames, c.interval_s,
                   c.seed);
  s += fmt::format("  specimen: nominal {:g} mm (true +{:g}), height {:g} mm, tilt {:g} deg\n",
                   c.nominal_diameter_mm, c.diameter_offset_mm, c.specimen_height_mm, c.tilt_deg);
  s += fmt::format("  last frame: bulge {:g} mm at {:g} mm, sway {:g} mm, ovalization {:g} mm\n",
                   c.final_deformation.bulge_amplitude_mm, c.final_deformation.bulge_height_mm,
                   c.final_deformation.sway_top_mm, c.final_deformation.ovalization_mm);
  s += "  board: " + board(c.board) + ", world board: " + board(c.world_board) +
       fmt::format(", {} views per pair\n", c.views_per_pair);
  s += fmt::format("  rig: {} pairs at +-{:g} deg, {:g} mm away, baseline {:g} mm, f {:g} px\n",
                   c.pairs, c.pair_azimuth_deg, c.distance_mm, c.baseline_mm, c.intrinsics.fx);
  if (c.bulge_onset_cycle > 0) {
    s += fmt::format(
        "  bulge onset: none before cycle {}, then growing linearly to the last frame\n",
        c.bulge_onset_cycle);
  }
  if (c.shift_from_frame >= 0) {
    s += fmt::format("  disturbance: pair {} moves by [{:g}, {:g}, {:g}] mm from frame {}\n",
                     c.shifted_pair, c.shift_mm.x(), c.shift_mm.y(), c.shift_mm.z(),
                     c.shift_from_frame);
  }
  return s;
}

}  // namespace tubescope::sim
