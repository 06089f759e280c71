#include "acquisition/sim/rig_family.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "acquisition/sim/texture.h"
#include "core/record/board_layout.h"

namespace tubescope::sim {
namespace {

// Every drawn parameter has its own key, so that a parameter added later leaves the others'
// values as they were.
enum Key : std::uint64_t {
  kDiameter = 1, kOffset, kSection1, kSection2, kTilt, kStaticOval, kOval, kOvalAngle,
  kBulge, kBulgeHeight, kBulgeSigma, kBulgeOnAxis, kBulgeSide, kBulgeAngle, kBulgeRing,
  kBulgeOvality, kSway, kMargin, kSensor, kDistance, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3,
  kAzimuth, kBaseline, kConvergence, kBoard, kReadNoise, kFullWell, kDefocus, kVignetting,
  kExposure, kSpeckle, kShiftFrame, kShiftLength, kShiftAngle, kBaseOff, kBaseOffLength,
  kBaseOffAngle, kLight
};

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : seed_(seed) {}
  double Uniform(Key k, double lo, double hi) const {
    return lo + (hi - lo) * HashUniform(Hash(seed_, 404, k));
  }
  bool Chance(Key k, double p) const { return Uniform(k, 0., 1.) < p; }

 private:
  std::uint64_t seed_;
};

struct Sensor {
  int width, height;
};
constexpr std::array<Sensor, 4> kSensors{{{1280, 1024}, {1600, 1200}, {2048, 1536}, {2448, 2048}}};

double Round(double v, double step) { return std::max(step, step * std::round(v / step)); }

// The specimen: diameter, sections, ovality, the bulge (anywhere around, a third of the time on
// the laser axis), the sway at the top.
void DrawSpecimen(const Draw& d, SimConfig& c) {
  const double D = std::round(d.Uniform(kDiameter, 100., 400.));
  c.nominal_diameter_mm = D;
  c.diameter_offset_mm = d.Uniform(kOffset, -0.4, 1.0);
  const double h1 = std::round(D * d.Uniform(kSection1, 0.6, 1.0));
  const double h2 = std::round(std::max(h1 + 150., D * d.Uniform(kSection2, 1.8, 2.5)));
  c.sections_mm = {h1, h2};
  c.specimen_height_mm = std::max(1000., std::round(6. * D));
  c.tilt_deg = d.Uniform(kTilt, 0., 0.5);
  c.static_ovalization_mm = d.Uniform(kStaticOval, 0., 0.5);
  Deformation& f = c.final_deformation;
  f.ovalization_mm = d.Uniform(kOval, 0., 0.6);
  f.ovalization_angle_rad = d.Uniform(kOvalAngle, 0., M_PI);
  f.bulge_amplitude_mm = d.Uniform(kBulge, 0., 10.);
  f.bulge_height_mm = h1 * d.Uniform(kBulgeHeight, 0.6, 1.3);
  f.bulge_sigma_mm = D * d.Uniform(kBulgeSigma, 0.12, 0.3);
  f.bulge_angle_rad = d.Chance(kBulgeOnAxis, 0.35) ? (d.Chance(kBulgeSide, 0.5) ? 0. : M_PI)
                                                   : d.Uniform(kBulgeAngle, 0., 2. * M_PI);
  f.bulge_ring = d.Uniform(kBulgeRing, 0., 1.);
  f.bulge_ovality = d.Uniform(kBulgeOvality, 0., 0.3);
  f.sway_top_mm = d.Uniform(kSway, 5., 20.);
  if (d.Chance(kBaseOff, 0.5)) {
    const double r = d.Uniform(kBaseOffLength, 20., 150.), a = d.Uniform(kBaseOffAngle, 0., 2 * M_PI);
    c.base_point_offset_mm = Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
  }
}

// The cameras: a sensor that gives at least 1 px/mm over the height to be seen (from the plate
// to above the stagger band and the upper section), a lens framing it with some margin, its
// distortion (up to strong barrel), the pairs' azimuth, baseline and toe-in. Returns px/mm on
// the axis.
double DrawCameras(const Draw& d, SimConfig& c) {
  const double D = c.nominal_diameter_mm;
  const double top = std::max(c.sections_mm.back() + 0.6 * D, 700.);
  const double seen = (top + 60.) * d.Uniform(kMargin, 1.1, 1.35);  // mm, over the height
  const double u = d.Uniform(kSensor, 0., 1.);
  std::size_t s = u < 0.25 ? 0 : u < 0.6 ? 1 : u < 0.85 ? 2 : 3;
  while (s + 1 < kSensors.size() && kSensors[s].height / seen < 1.0) ++s;
  const Sensor sensor = kSensors[s];
  const double px_per_mm =
      std::min(sensor.height / seen, sensor.width / (1.6 * D + 150.));  // the tube fits across
  c.camera_height_mm = 0.5 * (top - 60.);
  c.distance_mm = d.Uniform(kDistance, 900., 1700.) + 0.5 * D;
  const double f = px_per_mm * c.distance_mm;
  Intrinsics& in = c.intrinsics;
  in.width = sensor.width;
  in.height = sensor.height;
  in.fx = f;
  in.fy = f * (1. + d.Uniform(kFy, -5e-4, 5e-4));
  in.cx = 0.5 * sensor.width + d.Uniform(kCx, -0.01, 0.01) * sensor.width;
  in.cy = 0.5 * sensor.height + d.Uniform(kCy, -0.01, 0.01) * sensor.height;
  in.dist = {d.Uniform(kK1, -0.20, -0.02), d.Uniform(kK2, 0., 0.2), d.Uniform(kP1, -5e-4, 5e-4),
             d.Uniform(kP2, -5e-4, 5e-4), d.Uniform(kK3, -0.08, 0.02)};
  c.pair_azimuth_deg = d.Uniform(kAzimuth, 35., 60.);
  c.baseline_mm = d.Uniform(kBaseline, 120., 350.);
  c.convergence_mm = c.distance_mm * d.Uniform(kConvergence, 1.2, 2.2);
  c.light_intensity = 0.55 * std::pow(c.distance_mm / 1000., 2.) * d.Uniform(kLight, 0.85, 1.15);
  return px_per_mm;
}

// The boards, sized to the field of view as a lab would print them: the stereo board ~30 % of
// the image across at the views' middle distance, the world board ~40 % at the specimen.
void DrawBoards(const Draw& d, SimConfig& c, double px_per_mm) {
  const double across_mm = c.intrinsics.width / px_per_mm;  // at the axis' distance
  const double views_mm = across_mm * 0.8;                  // at the views' middle distance
  c.calibration_depth_mm = Eigen::Vector2d(0.65 * c.distance_mm, c.distance_mm);
  const double u = d.Uniform(kBoard, 0., 1.);
  if (u < 0.45 || u >= 0.8) {
    c.board = Board{BoardType::kChessboard, 9, 6, Round(0.3 * views_mm / 10., 5.)};
    c.world_board = Board{BoardType::kChessboard, 12, 9, Round(0.4 * across_mm / 13., 5.)};
    if (u >= 0.8) c.world_board = Board{BoardType::kDualCircles, 4, 11, Round(0.4 * across_mm / 17., 1.)};
  } else {
    c.board = Board{BoardType::kCirclesAsymmetric, 4, 11, Round(0.3 * views_mm / 11., 1.)};
    c.world_board = Board{BoardType::kCirclesAsymmetric, 6, 13, Round(0.4 * across_mm / 13., 1.)};
  }
  double u0, v0, u1, v1;
  BoardPointExtent(c.world_board, &u0, &v0, &u1, &v1);
  c.world_board_top_mm = c.camera_height_mm + 0.5 * (v1 - v0);
  c.views_per_pair = 12;
}

// Image quality, the paint's speckle for the resolution, the knocked pair.
void DrawConditions(const Draw& d, SimConfig& c, double px_per_mm) {
  RenderOptions& r = c.render;
  r.read_noise_dn = d.Uniform(kReadNoise, 0.5, 3.);
  r.full_well_e = d.Uniform(kFullWell, 6000., 20000.);
  r.defocus_sigma_px = d.Uniform(kDefocus, 0., 0.8);
  r.vignetting_power = d.Uniform(kVignetting, 2., 5.);
  r.exposure = 1.05 * d.Uniform(kExposure, 0.85, 1.1);
  c.speckle_scale = std::clamp(1.5 / px_per_mm * d.Uniform(kSpeckle, 0.8, 1.25), 0.5, 2.5);
  c.shifted_pair = "B";
  c.shift_from_frame = std::min(c.frames - 1, 2 + static_cast<int>(d.Uniform(kShiftFrame, 0., 3.)));
  const double length = d.Uniform(kShiftLength, 2., 6.), a = d.Uniform(kShiftAngle, 0., 2 * M_PI);
  c.shift_mm = Eigen::Vector3d(length * std::cos(a), 0., length * std::sin(a));
}

}  // namespace

SimConfig DrawnRig(std::uint64_t seed, int frames) {
  SimConfig c;
  c.preset = "drawn";
  c.seed = seed;
  c.frames = frames;
  const Draw d(seed);
  DrawSpecimen(d, c);
  const double px_per_mm = DrawCameras(d, c);
  DrawBoards(d, c, px_per_mm);
  DrawConditions(d, c, px_per_mm);
  return c;
}

std::string DrawnRigSummary(const SimConfig& c) {
  const Deformation& f = c.final_deformation;
  const double px_per_mm = c.intrinsics.fx / c.distance_mm;
  return fmt::format(
      "{}x{} {:.2f} px/mm, D {:g} mm, ±{:.0f}° b {:.0f} mm, k1 {:.3f}, {}, bulge {:.1f} mm at "
      "{:.0f}°, base off {:.0f} mm, B moved {:.1f} mm from frame {}",
      c.intrinsics.width, c.intrinsics.height, px_per_mm, c.nominal_diameter_mm,
      c.pair_azimuth_deg, c.baseline_mm, c.intrinsics.dist[0], ToString(c.board.type),
      f.bulge_amplitude_mm, f.bulge_angle_rad * 180. / M_PI, c.base_point_offset_mm.norm(),
      c.shift_mm.norm(), c.shift_from_frame);
}

}  // namespace tubescope::sim
