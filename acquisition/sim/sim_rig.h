// The simulated rig built from a SimConfig: cameras with their true intrinsics and poses,
// lights, the specimen at every frame, the calibration target poses, and the rig.yaml that
// describes it.
#pragma once

#include <vector>

#include "acquisition/sim/scene.h"
#include "acquisition/sim/sim_camera.h"
#include "acquisition/sim/sim_config.h"
#include "core/record/rig.h"

namespace tubescope::sim {

class SimRig {
 public:
  explicit SimRig(const SimConfig& config);

  const SimConfig& config() const { return config_; }
  const Rig& rig() const { return rig_; }
  // Cameras as calibrated (before any disturbance), in rig order.
  const std::vector<SimCamera>& cameras() const { return cameras_; }
  // Cameras as they are at `frame` (the shifted pair moved).
  std::vector<SimCamera> CamerasAt(int frame) const;
  Eigen::Vector3d ShiftAt(int frame, const std::string& camera_id) const;

  Deformation DeformationAt(int frame) const;
  Specimen SpecimenAt(int frame) const;
  double TimestampAt(int frame) const { return frame * config_.interval_s; }
  // The loading history on the cameras' clock: the top's lateral displacement, linear between
  // the frames (each frame a peak of the cyclic history, DeformationAt's sway_top_mm), 0 before
  // the first; and the controller's cycle count (a cycle begins where pull turns to push).
  double DisplacementAt(double t_s) const;
  int CycleAt(double t_s) const;
  // The lateral force (kN) at each of `times_s` (ascending, the cameras' clock): a Bouc-Wen
  // hysteresis driven by DisplacementAt from rest, F = k (a u + (1 - a) u_y z),
  // dz = (1 - |z| (0.55 sgn(du z) + 0.45)) du / u_y, integrated in steps of 0.05 s; elastic
  // (k u) where lateral_yield_mm is 0.
  std::vector<double> LateralForce(const std::vector<double>& times_s) const;
  // The first frame with a bulge when config().bulge_onset_cycle > 0 (the first frame of that
  // cycle; frames() when the test ends before it), else 0.
  int BulgeOnsetFrame() const;

  // Scenes: the lab without specimen plus a target, and the lab with the specimen.
  Scene CalibrationScene(const Target& target) const;
  Scene FrameScene(int frame) const;

  Target WorldTarget() const;  // T_world_board = identity by definition of the world frame
  // Board poses for the stereo views of pair `pair_index` (deterministic from the seed).
  std::vector<Target> StereoTargets(int pair_index) const;

 private:
  double SwayTopAt(int frame) const;
  void PlacePair(int p, const Eigen::Vector3d& look_point, const Eigen::Vector3d& down);

  SimConfig config_;
  Rig rig_;
  std::vector<SimCamera> cameras_;
  std::vector<Light> lights_;
  Specimen base_specimen_;
};

}  // namespace tubescope::sim
