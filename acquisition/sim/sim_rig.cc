#include "acquisition/sim/sim_rig.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>

#include "core/record/board_layout.h"
#include "core/util/error.h"

namespace tubescope::sim {
namespace {

constexpr double kDeg = M_PI / 180.;

double Uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, double lo, double hi) {
  return lo + (hi - lo) * HashUniform(Hash(seed, a, b));
}

// Extent of the pattern's points in board coordinates.
Eigen::Vector2d PatternCenter(const Board& b) {
  double u0, v0, u1, v1;
  BoardPointExtent(b, &u0, &v0, &u1, &v1);
  return {0.5 * (u0 + u1), 0.5 * (v0 + v1)};
}

// A camera's intrinsics varied about the nominal ones (seeded by the camera's index), as a
// batch of real cameras of one model differs.
void VaryIntrinsics(const SimConfig& c, int index, Intrinsics& in) {
  const std::uint64_t k = Hash(c.seed, 202, static_cast<std::uint64_t>(index));
  in.fx *= 1. + Uniform(k, 1, 0, -0.01, 0.01);
  in.fy = in.fx * (c.intrinsics.fy / c.intrinsics.fx) * (1. + Uniform(k, 2, 0, -5e-4, 5e-4));
  in.cx += Uniform(k, 3, 0, -10., 10.);
  in.cy += Uniform(k, 4, 0, -8., 8.);
  in.dist[0] += Uniform(k, 5, 0, -0.02, 0.02);
  in.dist[1] += Uniform(k, 6, 0, -0.03, 0.03);
  in.dist[2] += Uniform(k, 7, 0, -3e-4, 3e-4);
  in.dist[3] += Uniform(k, 8, 0, -3e-4, 3e-4);
  in.dist[4] += Uniform(k, 9, 0, -0.02, 0.02);
}

// Whether the whole board (with its margin) lies inside both images, seen from the front (the
// images' size: `in`'s).
bool SeenWhole(const Target& t, const Eigen::Vector3d& p_center,
               std::initializer_list<const SimCamera*> cams, const Intrinsics& in) {
  double u0, v0, u1, v1;
  t.Extent(&u0, &v0, &u1, &v1);
  bool ok = true;
  for (const SimCamera* cam : cams) {
    const Eigen::Vector3d n = t.T_world_board.linear().col(2);
    if (n.dot(p_center - cam->center_world()) <= 0.) ok = false;
    for (const Eigen::Vector3d& corner :
         {Eigen::Vector3d(u0, v0, 0.), Eigen::Vector3d(u1, v0, 0.), Eigen::Vector3d(u0, v1, 0.),
          Eigen::Vector3d(u1, v1, 0.)}) {
      const Eigen::Vector3d p_cam = cam->T_world_cam.inverse() * (t.T_world_board * corner);
      if (p_cam.z() <= 0.) {
        ok = false;
        break;
      }
      const Eigen::Vector2d px = cam->intrinsics.Project(p_cam);
      if (px.x() < 20. || px.y() < 20. || px.x() > in.width - 21. || px.y() > in.height - 21.) {
        ok = false;
      }
    }
  }
  return ok;
}

}  // namespace

SimRig::SimRig(const SimConfig& c) : config_(c) {
  if (c.pairs < 2) throw Error("simulator: at least 2 stereo pairs are needed");
  if (c.frames < 1) throw Error("simulator: --frames must be at least 1");
  const Board& wb = c.world_board;
  const Eigen::Vector2d wc = PatternCenter(wb);
  // World frame = world board frame. The specimen stands where the board stood: its axis
  // in the board plane (z = 0) below the pattern's centre.
  const Eigen::Vector3d base(wc.x(), c.world_board_top_mm, 0.);
  const Eigen::Vector3d down(0., 1., 0.);
  const Eigen::Vector3d toward_cameras(0., 0., -1.);

  Specimen& s = base_specimen_;
  s.base_world = base;
  s.axis = (Eigen::AngleAxisd(c.tilt_deg * kDeg, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(0.5 * c.tilt_deg * kDeg, Eigen::Vector3d::UnitX()) * (-down))
               .normalized();
  const Eigen::Vector3d laser(1., 0., 0.);
  s.e_x = (laser - laser.dot(s.axis) * s.axis).normalized();
  s.radius_mm = 0.5 * (c.nominal_diameter_mm + c.diameter_offset_mm);
  s.height_mm = c.specimen_height_mm;
  s.speckle.seed = Hash(c.seed, 101);
  if (c.speckle_scale != 1.) {
    s.speckle.cell_mm *= c.speckle_scale;
    s.speckle.radius_min_mm *= c.speckle_scale;
    s.speckle.radius_max_mm *= c.speckle_scale;
  }
  s.speckle.period_u_mm = 2. * M_PI * s.radius_mm;
  s.Prepare();

  // Pairs spread symmetrically around the bisector, left to right as seen from the cameras.
  rig_.units = "mm";
  rig_.board = c.board;
  rig_.world_board = c.world_board;
  for (Board* b : {&rig_.board, &rig_.world_board}) {  // what the printed board's sheet says
    if (b->type != BoardType::kChessboard) b->circle_diameter_mm = SimDiscDiameterMm(*b);
  }
  rig_.world_board_given = true;
  const Eigen::Vector3d look_point = base + c.camera_height_mm * (-down);
  if (!c.placed_cameras.empty() && c.placed_cameras.size() != 2u * c.pairs) {
    throw Error(fmt::format("simulator: {} placed cameras for {} pairs (expected two a pair)",
                            c.placed_cameras.size(), c.pairs));
  }
  for (int p = 0; p < c.pairs; ++p) PlacePair(p, look_point, down);
  tubescope::Specimen& sp = rig_.specimen;
  sp.nominal_diameter_mm = c.nominal_diameter_mm;
  sp.up_world = -down;
  sp.base_point_world = base + c.base_point_offset_mm.x() * s.e_x +
                        c.base_point_offset_mm.y() * s.e_x.cross(s.axis).normalized();
  sp.sections_mm = c.sections_mm;
  sp.height_mm = c.specimen_height_mm;
  const double half = 0.5 * c.nominal_diameter_mm + 60.;
  const double top = c.camera_height_mm * 2. + 50.;
  sp.roi_world.min = Eigen::Vector3d(base.x() - half - 40., base.y() - top, -half);
  sp.roi_world.max = Eigen::Vector3d(base.x() + half + 40., base.y() - 3., half);
  rig_.lasers.axis_world = laser;
  rig_.acquisition.interval_s = c.interval_s;
  // Derive pairs and validate exactly as a loaded rig.yaml would be.
  rig_.pairs.clear();
  for (int p = 0; p < c.pairs; ++p) {
    rig_.pairs.push_back(StereoPair{std::string(1, static_cast<char>('A' + p)), 2 * p, 2 * p + 1});
  }
  rig_.Validate("simulated rig");
}

// Pair p's two cameras (spread symmetrically around the bisector, left to right as seen from
// the cameras, converging in front of the pair) and its light.
void SimRig::PlacePair(int p, const Eigen::Vector3d& look_point, const Eigen::Vector3d& down) {
  const SimConfig& c = config_;
  const double az =
      c.pairs == 1 ? 0.
                   : (-c.pair_azimuth_deg + 2. * c.pair_azimuth_deg * p / (c.pairs - 1)) * kDeg;
  // az < 0: to the left (-x) of the bisector.
  const Eigen::Vector3d dir(std::sin(az), 0., -std::cos(az));  // from axis toward the pair
  const Eigen::Vector3d center = look_point + c.distance_mm * dir;
  const Eigen::Vector3d view = -dir;
  const Eigen::Vector3d right = down.cross(view).normalized();
  const Eigen::Vector3d converge = center + c.convergence_mm * view;
  const std::string pair_id(1, static_cast<char>('A' + p));
  Eigen::Vector3d light_center = center;
  if (!c.placed_cameras.empty()) {
    light_center = 0.5 * (c.placed_cameras[2 * p].position_world +
                          c.placed_cameras[2 * p + 1].position_world);
  }
  for (int side = 0; side < 2; ++side) {
    const int index = 2 * p + side;
    SimCamera cam;
    cam.id = "cam" + std::to_string(index);
    if (c.placed_cameras.empty()) {
      cam.intrinsics = c.intrinsics;
      if (c.vary_intrinsics) VaryIntrinsics(c, index, cam.intrinsics);
      const Eigen::Vector3d position = center + (side == 0 ? -0.5 : 0.5) * c.baseline_mm * right;
      cam.T_world_cam = LookAt(position, converge, down);
    } else {
      const PlacedCamera& placed = c.placed_cameras[index];
      cam.intrinsics = placed.intrinsics;
      const double angle = placed.rotation_world_cam.norm();
      cam.T_world_cam = Eigen::Isometry3d::Identity();
      if (angle > 0.) {
        cam.T_world_cam.linear() =
            Eigen::AngleAxisd(angle, placed.rotation_world_cam / angle).toRotationMatrix();
      }
      cam.T_world_cam.translation() = placed.position_world;
    }
    cameras_.push_back(cam);
    rig_.cameras.push_back(Camera{cam.id, pair_id, side == 0 ? Side::kLeft : Side::kRight,
                                  "SIM-" + std::to_string(index)});
  }
  lights_.push_back(Light{light_center + 150. * (-down), c.light_intensity});
}

Eigen::Vector3d SimRig::ShiftAt(int frame, const std::string& camera_id) const {
  const int index = rig_.CameraIndex(camera_id);
  if (config_.shift_from_frame < 0 || frame < config_.shift_from_frame || index < 0) {
    return Eigen::Vector3d::Zero();
  }
  return rig_.cameras[index].pair == config_.shifted_pair ? config_.shift_mm
                                                          : Eigen::Vector3d::Zero();
}

std::vector<SimCamera> SimRig::CamerasAt(int frame) const {
  std::vector<SimCamera> out = cameras_;
  for (SimCamera& cam : out) cam.T_world_cam.translation() += ShiftAt(frame, cam.id);
  return out;
}

double SimRig::SwayTopAt(int frame) const {
  const double t = config_.frames > 1 ? static_cast<double>(frame) / (config_.frames - 1) : 0.;
  return config_.final_deformation.sway_top_mm * t * (frame % 2 ? 1. : -1.);  // growing peaks
}

int SimRig::BulgeOnsetFrame() const {
  if (config_.bulge_onset_cycle <= 0) return 0;
  for (int f = 0; f < config_.frames; ++f) {
    if (CycleAt(TimestampAt(f)) >= config_.bulge_onset_cycle) return f;
  }
  return config_.frames;  // the test ends before
}

Deformation SimRig::DeformationAt(int frame) const {
  const double t = config_.frames > 1 ? static_cast<double>(frame) / (config_.frames - 1) : 0.;
  Deformation d = config_.final_deformation;
  if (config_.bulge_onset_cycle <= 0) {
    d.bulge_amplitude_mm *= t * t;  // local buckling grows late in the test
  } else {
    // Nothing before the onset cycle's first frame, then a linear growth to the full amplitude
    // at the last frame (a buckle, once started, grows with every cycle).
    const int on = BulgeOnsetFrame(), last = config_.frames - 1;
    d.bulge_amplitude_mm *= frame < on ? 0. : static_cast<double>(frame - on + 1) / (last - on + 1);
  }
  d.sway_top_mm = SwayTopAt(frame);  // cyclic lateral load
  d.ovalization_mm = config_.static_ovalization_mm + d.ovalization_mm * t;
  d.flaking = std::min(1., config_.flaking_per_frame * frame);
  d.axial_strain = config_.axial_strain_final * t;
  d.radial_strain = -config_.poisson_ratio * d.axial_strain;
  d.rotate_sections = config_.rotate_sections;
  return d;
}

double SimRig::DisplacementAt(double t) const {
  if (t <= TimestampAt(0) || config_.frames < 1) return SwayTopAt(0);
  const int last = config_.frames - 1;
  if (t >= TimestampAt(last)) return SwayTopAt(last);
  const int k = std::min(last - 1, static_cast<int>(std::floor(t / config_.interval_s)));
  const double w = (t - TimestampAt(k)) / config_.interval_s;
  return (1. - w) * SwayTopAt(k) + w * SwayTopAt(k + 1);
}

std::vector<double> SimRig::LateralForce(const std::vector<double>& times) const {
  const double k = config_.lateral_stiffness_kN_mm, uy = config_.lateral_yield_mm;
  const double a = config_.post_yield_ratio;
  std::vector<double> out;
  out.reserve(times.size());
  if (uy <= 0.) {
    for (double t : times) out.push_back(k * DisplacementAt(t));
    return out;
  }
  constexpr double kStep = 0.05;
  double t = std::min(times.empty() ? 0. : times.front(), TimestampAt(0));
  double u = DisplacementAt(t), z = 0.;
  for (double target : times) {
    while (t < target) {
      const double next = std::min(target, t + kStep);
      const double u_next = DisplacementAt(next), du = u_next - u;
      const double sign = du * z >= 0. ? 1. : -1.;
      z += (1. - std::abs(z) * (0.55 * sign + 0.45)) * du / uy;
      u = u_next;
      t = next;
    }
    out.push_back(k * (a * u + (1. - a) * uy * z));
  }
  return out;
}

int SimRig::CycleAt(double t) const {
  int cycle = 1;
  for (int k = 2; k + 1 < config_.frames; k += 2) {  // pull peak k, push peak k + 1
    const double a = DisplacementAt(TimestampAt(k)), b = DisplacementAt(TimestampAt(k + 1));
    if (!(a < 0. && b > 0.)) continue;
    const double crossing = TimestampAt(k) + a / (a - b) * config_.interval_s;
    if (t > crossing) ++cycle;
  }
  return cycle;
}

Specimen SimRig::SpecimenAt(int frame) const {
  Specimen s = base_specimen_;
  s.deformation = DeformationAt(frame);
  s.Prepare();
  return s;
}

Scene SimRig::CalibrationScene(const Target& target) const {
  Scene scene;
  scene.target = target;
  scene.base_point = base_specimen_.base_world;
  scene.up = rig_.specimen.up_world;
  scene.lights = lights_;
  scene.Prepare();
  return scene;
}

Scene SimRig::FrameScene(int frame) const {
  Scene scene;
  scene.specimen = SpecimenAt(frame);
  scene.base_point = base_specimen_.base_world;
  scene.up = rig_.specimen.up_world;
  scene.lights = lights_;
  scene.Prepare();
  return scene;
}

Target SimRig::WorldTarget() const {
  Target t;
  t.board = config_.world_board;
  t.T_world_board = Eigen::Isometry3d::Identity();
  return t;
}

std::vector<Target> SimRig::StereoTargets(int pair_index) const {
  const SimCamera& left = cameras_.at(2 * pair_index);
  const SimCamera& right = cameras_.at(2 * pair_index + 1);
  const Eigen::Vector3d center = 0.5 * (left.center_world() + right.center_world());
  const Eigen::Matrix3d R = left.T_world_cam.linear();
  const Eigen::Vector3d x_p = R.col(0), y_p = R.col(1), view = R.col(2);
  const Board& b = config_.board;
  const Eigen::Vector2d pc = PatternCenter(b);
  const Intrinsics& in = left.intrinsics;
  const double tan_h = 0.5 * in.width / in.fx, tan_v = 0.5 * in.height / in.fy;
  std::vector<Target> targets;
  const std::uint64_t seed = Hash(config_.seed, 303, static_cast<std::uint64_t>(pair_index));
  for (int view_index = 0; view_index < config_.views_per_pair; ++view_index) {
    bool placed = false;
    for (int attempt = 0; attempt < 500 && !placed; ++attempt) {
      const std::uint64_t k =
          Hash(seed, static_cast<std::uint64_t>(view_index), static_cast<std::uint64_t>(attempt));
      // The first 9 views walk a 3x3 grid over the image, the rest are random.
      double ox, oy;
      if (view_index < 9) {
        ox = (view_index % 3 - 1) * 0.62 + Uniform(k, 1, 0, -0.08, 0.08);
        oy = (view_index / 3 - 1) * 0.56 + Uniform(k, 2, 0, -0.08, 0.08);
      } else {
        ox = Uniform(k, 1, 0, -0.65, 0.65);
        oy = Uniform(k, 2, 0, -0.6, 0.6);
      }
      // Pull the target towards the centre when it does not fit (late attempts).
      const double shrink = 1. - 0.6 * attempt / 500.;
      ox *= shrink;
      oy *= shrink;
      const double depth =
          Uniform(k, 3, 0, config_.calibration_depth_mm.x(), config_.calibration_depth_mm.y());
      const Eigen::Vector3d p_center =
          center + depth * (view + ox * tan_h * x_p + oy * tan_v * y_p).normalized();
      const double max_tilt = config_.max_tilt_deg * kDeg;
      const double ax = Uniform(k, 4, 0, -max_tilt, max_tilt);
      const double ay = Uniform(k, 5, 0, -max_tilt, max_tilt);
      const double roll = Uniform(k, 6, 0, -12. * kDeg, 12. * kDeg);
      if (std::hypot(ax, ay) > max_tilt * 1.05) continue;
      Eigen::Matrix3d Rb;
      Rb.col(0) = x_p;
      Rb.col(1) = y_p;
      Rb.col(2) = view;
      Rb = Rb * Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()).toRotationMatrix() *
           Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()).toRotationMatrix() *
           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Target t;
      t.board = b;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Rb;
      T.translation() = p_center - Rb * Eigen::Vector3d(pc.x(), pc.y(), 0.);
      t.SetPose(T);
      if (SeenWhole(t, p_center, {&left, &right}, in)) {
        targets.push_back(t);
        placed = true;
      }
    }
    if (!placed) {
      throw Error("simulator: could not place stereo view " + std::to_string(view_index) +
                  " of pair " + std::string(1, static_cast<char>('A' + pair_index)) +
                  " inside both images");
    }
  }
  return targets;
}

}  // namespace tubescope::sim
