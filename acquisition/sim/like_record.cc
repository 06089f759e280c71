#include "acquisition/sim/like_record.h"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "acquisition/sim/texture.h"
#include "core/record/board_layout.h"
#include "core/util/error.h"

namespace tubescope::sim {
namespace {

constexpr double kDeg = M_PI / 180.;

// Where SimRig stands the specimen: below the world board's pattern centre (sim_rig.cc).
Eigen::Vector3d SimBase(const SimConfig& c) {
  double u0, v0, u1, v1;
  BoardPointExtent(c.world_board, &u0, &v0, &u1, &v1);
  return {0.5 * (u0 + u1), c.world_board_top_mm, 0.};
}

// The rigid motion from the record's world to the simulator's: the axis' foot on the base
// plane to SimBase, the lasers (made horizontal) to +x, up to -y.
Eigen::Isometry3d SimFromRecord(const Rig& rig, const Eigen::Vector3d& foot,
                                const Eigen::Vector3d& sim_base) {
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  Eigen::Vector3d ex = rig.lasers.axis_world - rig.lasers.axis_world.dot(up) * up;
  if (ex.norm() < 1e-6) {
    throw Error(
        "rig.yaml: lasers.axis_world is along specimen.up_world; a rig like it cannot be "
        "laid out (expected the lasers across the specimen)");
  }
  ex.normalize();
  Eigen::Matrix3d R;
  R.row(0) = ex.transpose();
  R.row(1) = -up.transpose();
  R.row(2) = up.cross(ex).transpose();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = sim_base - R * foot;
  return T;
}

PlacedCamera Placed(const CameraCalibration& cc, const Eigen::Isometry3d& sim_from_record) {
  PlacedCamera p;
  Intrinsics& in = p.intrinsics;
  in.width = cc.image_size.width;
  in.height = cc.image_size.height;
  in.fx = cc.K.at<double>(0, 0);
  in.fy = cc.K.at<double>(1, 1);
  in.cx = cc.K.at<double>(0, 2);
  in.cy = cc.K.at<double>(1, 2);
  for (int k = 0; k < 5; ++k) in.dist[k] = cc.dist.at<double>(0, k);
  const Eigen::Isometry3d T = sim_from_record * cc.T_world_cam;
  const Eigen::AngleAxisd aa(T.linear());
  p.rotation_world_cam = aa.angle() * aa.axis();
  p.position_world = T.translation();
  return p;
}

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : seed_(seed) {}
  double Uniform(int key, double lo, double hi) const {
    return lo + (hi - lo) * HashUniform(Hash(seed_, 505, static_cast<std::uint64_t>(key)));
  }

 private:
  std::uint64_t seed_;
};

}  // namespace

SimConfig LikeRecord(const Rig& rig, const Calibration& calibration,
                     const std::optional<RecordAxis>& axis) {
  SimConfig c;
  c.preset = "like";
  c.calibration_images = false;
  c.vary_intrinsics = false;
  c.pairs = static_cast<int>(rig.pairs.size());
  const Eigen::Vector3d up = rig.specimen.up_world.normalized();
  Eigen::Vector3d dir = axis ? axis->direction_world.normalized() : up;
  if (dir.dot(up) < 0.) dir = -dir;
  if (dir.dot(up) < 0.5) throw Error("the specimen's axis lies more than 60° from up_world");
  const Eigen::Vector3d point = axis ? axis->point_world : rig.specimen.base_point_world;
  const Eigen::Vector3d foot =
      point + (rig.specimen.base_point_world - point).dot(up) / dir.dot(up) * dir;
  const Eigen::Isometry3d T = SimFromRecord(rig, foot, SimBase(c));
  // SimRig tilts the axis by tilt_deg about z and half that about x: hypot(1, 1/2) times
  // tilt_deg in all. The size of the record's tilt is kept, not its direction.
  c.tilt_deg = std::acos(std::clamp(dir.dot(up), -1., 1.)) / kDeg / std::hypot(1., 0.5);
  const Eigen::Vector3d off = rig.specimen.base_point_world - foot;
  c.base_point_offset_mm = {off.dot(T.linear().row(0)), -off.dot(T.linear().row(2))};

  double height = 0., distance = 0., baseline = 0., fx = 0.;
  for (const StereoPair& pair : rig.pairs) {
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (int index : {pair.left, pair.right}) {
      const std::string& id = rig.cameras.at(index).id;
      const CameraCalibration* cc = calibration.Camera(id);
      if (!cc) throw Error(fmt::format("camera {} is not in the calibration", id));
      c.placed_cameras.push_back(Placed(*cc, T));
      height += (cc->T_world_cam.translation() - foot).dot(up);
      fx += cc->K.at<double>(0, 0);
      mid += 0.5 * cc->T_world_cam.translation();
    }
    const auto n = c.placed_cameras.size();
    baseline +=
        (c.placed_cameras[n - 1].position_world - c.placed_cameras[n - 2].position_world).norm();
    const Eigen::Vector3d d = mid - foot;
    distance += (d - d.dot(up) * up).norm();
  }
  const double cameras = static_cast<double>(c.placed_cameras.size());
  c.camera_height_mm = height / cameras;
  c.distance_mm = distance / c.pairs;
  c.baseline_mm = baseline / c.pairs;
  c.intrinsics = c.placed_cameras.front().intrinsics;
  c.intrinsics.fx = fx / cameras;  // the mean lens: DrawLikeRecord's pixel scale
  c.light_intensity = 0.55 * std::pow(c.distance_mm / 1000., 2.);

  c.nominal_diameter_mm = rig.specimen.nominal_diameter_mm;
  c.sections_mm = rig.specimen.sections_mm;
  c.specimen_height_mm =
      rig.specimen.height_mm.value_or(std::max(1000., 6. * c.nominal_diameter_mm));
  c.final_deformation = Deformation{};
  c.final_deformation.bulge_amplitude_mm = 0.;
  c.final_deformation.bulge_height_mm = c.sections_mm.empty() ? 110. : c.sections_mm.front();
  c.diameter_offset_mm = 0.;
  return c;
}

SimConfig DrawLikeRecord(const SimConfig& like, std::uint64_t seed, int frames) {
  SimConfig c = like;
  c.seed = seed;
  c.frames = frames;
  const Draw d(seed);
  const double D = c.nominal_diameter_mm;
  const double h1 = c.sections_mm.empty() ? D : c.sections_mm.front();
  c.diameter_offset_mm = d.Uniform(1, -0.4, 1.0);
  c.static_ovalization_mm = d.Uniform(2, 0., 0.5);
  Deformation& f = c.final_deformation;
  f.ovalization_mm = d.Uniform(3, 0., 0.6);
  f.ovalization_angle_rad = d.Uniform(4, 0., M_PI);
  f.bulge_amplitude_mm = d.Uniform(5, 0., 10.);
  f.bulge_height_mm = h1 * d.Uniform(6, 0.6, 1.3);
  f.bulge_sigma_mm = D * d.Uniform(7, 0.12, 0.3);
  f.bulge_angle_rad = d.Uniform(8, 0., 2. * M_PI);
  f.bulge_ring = d.Uniform(9, 0., 1.);
  f.bulge_ovality = d.Uniform(10, 0., 0.3);
  f.sway_top_mm = d.Uniform(11, 5., 20.);
  RenderOptions& r = c.render;
  r.read_noise_dn = d.Uniform(12, 0.5, 3.);
  r.full_well_e = d.Uniform(13, 6000., 20000.);
  r.defocus_sigma_px = d.Uniform(14, 0., 0.8);
  r.vignetting_power = d.Uniform(15, 2., 5.);
  r.exposure = 1.05 * d.Uniform(16, 0.85, 1.1);
  const double px_per_mm = c.intrinsics.fx / c.distance_mm;
  c.speckle_scale = std::clamp(1.5 / px_per_mm * d.Uniform(17, 0.8, 1.25), 0.5, 2.5);
  c.shifted_pair = "B";
  if (frames < 2) {
    c.shift_from_frame = -1;
    return c;
  }
  c.shift_from_frame = 1 + static_cast<int>(d.Uniform(18, 0., frames - 1.));
  const double length = d.Uniform(19, 1., 6.), a = d.Uniform(20, 0., 2. * M_PI);
  c.shift_mm = Eigen::Vector3d(length * std::cos(a), 0., length * std::sin(a));
  return c;
}

}  // namespace tubescope::sim
