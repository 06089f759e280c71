// Parameters of a simulated test record, and the named presets (docs/simulator.md).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "acquisition/sim/render.h"
#include "acquisition/sim/scene.h"
#include "acquisition/sim/sim_camera.h"
#include "core/record/rig.h"

namespace tubescope::sim {

// A camera given whole instead of drawn from the layout parameters: its intrinsics (image size
// included) and its pose in the simulator's world (the world board's frame: y down, the
// specimen's base at (world board centre x, world_board_top_mm, 0), the lasers along x).
struct PlacedCamera {
  Intrinsics intrinsics;
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();   // mm
  Eigen::Vector3d rotation_world_cam = Eigen::Vector3d::Zero();  // angle-axis (rad)

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("intrinsics", s.intrinsics);
    v("position_world", s.position_world);
    v("rotation_world_cam", s.rotation_world_cam);
  }
};

struct SimConfig {
  std::string preset = "default";
  int frames = 12;
  std::uint64_t seed = 1;
  double interval_s = 60.;

  // Specimen.
  double nominal_diameter_mm = 203.;
  double diameter_offset_mm = 0.3;  // true diameter = nominal + offset (mill tolerance)
  double specimen_height_mm = 1200.;
  std::vector<double> sections_mm{150., 450.};
  double tilt_deg = 0.25;  // installation tilt of the axis
  Deformation final_deformation{8.0, 110., 35., 1.92, 0.6, 15.0, 0.4, 0.6};
  // Ovality of the tube as made (mm, cos 2 theta at final_deformation.ovalization_angle_rad):
  // there from the first frame, the loading's ovalization grows on top of it.
  double static_ovalization_mm = 0.;
  // rig.yaml's base_point_world: the base plane's point this far from the axis (mm, along the
  // specimen's X and Z at the base); the base plane is perpendicular to the axis at rest.
  Eigen::Vector2d base_point_offset_mm = Eigen::Vector2d::Zero();

  // Targets.
  Board board{BoardType::kChessboard, 9, 6, 25.};
  Board world_board{BoardType::kChessboard, 12, 9, 40.};
  double world_board_top_mm = 600.;  // height of the world board's first row above the base
  int views_per_pair = 14;
  bool calibration_images = true;  // false: no calibration/ views (tests that use the truth
                                   // calibration; `tubescope calibrate` cannot run then)
  double max_tilt_deg = 35.;
  Eigen::Vector2d calibration_depth_mm{650., 1000.};  // the stereo views' board distances

  // Rig: two (or more) pairs around the specimen.
  int pairs = 2;
  double pair_azimuth_deg = 45.;   // pairs at +-azimuth from the bisector
  double distance_mm = 1000.;      // pair centre to specimen axis
  double camera_height_mm = 350.;  // above the base
  double baseline_mm = 200.;
  double convergence_mm = 1600.;  // toe-in: both cameras aim at a point this far ahead
  Intrinsics intrinsics{
      1600, 1200, 1500., 1500.75, 800., 600., {-0.10, 0.15, 0.0004, -0.0003, -0.05}};
  bool vary_intrinsics = true;  // each camera's lens differs slightly (seeded)
  // Non-empty: exactly these cameras, two per pair in rig order (left, right), instead of the
  // layout above (pair_azimuth_deg .. intrinsics, vary_intrinsics unused); e.g. a recorded
  // rig's calibrated cameras (like_record.h).
  std::vector<PlacedCamera> placed_cameras;

  // Disturbance: from `shift_from_frame` on, every camera of `shifted_pair` moves by
  // `shift_mm` (world) without recalibration. -1 = no disturbance.
  std::string shifted_pair = "B";
  int shift_from_frame = -1;
  Eigen::Vector3d shift_mm = Eigen::Vector3d::Zero();

  double laser_noise_mm = 0.3;
  RenderOptions render;
  double light_intensity = 0.55;  // each pair's lamp (Light::intensity)
  double speckle_scale = 1.;      // the paint's dots and cells times this (1: 4 mm cells)

  // The loading frame's log (truth/controller_log.csv): the lateral displacement
  // that sways the top, sampled every `controller_sample_s` on the controller's clock, which
  // this many seconds added give the cameras' clock; the force from it by a Bouc-Wen
  // hysteresis (SimRig::LateralForce): initial stiffness `lateral_stiffness_kN_mm`, yield at
  // `lateral_yield_mm` (0 = elastic), post-yield stiffness `post_yield_ratio` of the initial.
  double controller_offset_s = -12.5;
  double controller_sample_s = 0.5;
  double lateral_stiffness_kN_mm = 1.5;
  double lateral_yield_mm = 6.;
  double post_yield_ratio = 0.1;
  // The onset of local buckling: 0 = the bulge grows from the first frame as t^2;
  // N >= 1 = no bulge before cycle N's first frame, then linear growth to its final amplitude.
  int bulge_onset_cycle = 0;
  // The paint at the bulge flaking off: Deformation::flaking grows by this much a frame (to 1).
  double flaking_per_frame = 0.;
  // The column shortening under its axial load: the axis's strain grows linearly to this at
  // the last frame, the radius's with it by -poisson_ratio times it (steel); and the sections
  // rotate with the deflected axis (bending: axial strain across each section) unless
  // rotate_sections is false.
  double axial_strain_final = -0.0015;
  double poisson_ratio = 0.3;
  bool rotate_sections = true;

  template <class Self, class Visit>
  static void Fields(Self& s, Visit& v) {
    v("preset", s.preset);
    v("frames", s.frames);
    v("seed", s.seed);
    v("interval_s", s.interval_s);
    v("nominal_diameter_mm", s.nominal_diameter_mm);
    v("diameter_offset_mm", s.diameter_offset_mm);
    v("specimen_height_mm", s.specimen_height_mm);
    v("sections_mm", s.sections_mm);
    v("tilt_deg", s.tilt_deg);
    v("final_deformation", s.final_deformation);
    v("static_ovalization_mm", s.static_ovalization_mm);
    v("base_point_offset_mm", s.base_point_offset_mm);
    v("board", s.board);
    v("world_board", s.world_board);
    v("world_board_top_mm", s.world_board_top_mm);
    v("views_per_pair", s.views_per_pair);
    v("calibration_images", s.calibration_images);
    v("max_tilt_deg", s.max_tilt_deg);
    v("calibration_depth_mm", s.calibration_depth_mm);
    v("pairs", s.pairs);
    v("pair_azimuth_deg", s.pair_azimuth_deg);
    v("distance_mm", s.distance_mm);
    v("camera_height_mm", s.camera_height_mm);
    v("baseline_mm", s.baseline_mm);
    v("convergence_mm", s.convergence_mm);
    v("intrinsics", s.intrinsics);
    v("vary_intrinsics", s.vary_intrinsics);
    v("placed_cameras", s.placed_cameras);
    v("shifted_pair", s.shifted_pair);
    v("shift_from_frame", s.shift_from_frame);
    v("shift_mm", s.shift_mm);
    v("laser_noise_mm", s.laser_noise_mm);
    v("render", s.render);
    v("light_intensity", s.light_intensity);
    v("speckle_scale", s.speckle_scale);
    v("controller_offset_s", s.controller_offset_s);
    v("controller_sample_s", s.controller_sample_s);
    v("lateral_stiffness_kN_mm", s.lateral_stiffness_kN_mm);
    v("lateral_yield_mm", s.lateral_yield_mm);
    v("post_yield_ratio", s.post_yield_ratio);
    v("bulge_onset_cycle", s.bulge_onset_cycle);
    v("flaking_per_frame", s.flaking_per_frame);
    v("axial_strain_final", s.axial_strain_final);
    v("poisson_ratio", s.poisson_ratio);
    v("rotate_sections", s.rotate_sections);
  }
};

// Scales the image size and focal length by `factor` (e.g. 0.5 for 800x600), principal
// point to the centre: the same scene on a smaller sensor, for quick records.
void ScaleImages(SimConfig* config, double factor);

std::vector<std::string> PresetNames();
// The preset `name` with `seed` (its noise, views and lens batch) and `frames` (0: the
// preset's); "drawn" draws the whole rig from the seed as well (rig_family.h). Throws
// tubescope::Error naming the preset and listing the known ones.
SimConfig Preset(const std::string& name, std::uint64_t seed = 1, int frames = 0);
// One line per parameter for docs and `simulate --help`.
std::string DescribePreset(const SimConfig& config);
// Every parameter, as JSON (SimConfig::Fields): the simulator's inputs, e.g. for caches.
std::string DescribeConfig(const SimConfig& config);

}  // namespace tubescope::sim
