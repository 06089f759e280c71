// Material points followed on rendered frames: the reference frame's pixels on the tube in one
// camera are material points (the simulator's speckle is painted in material coordinates);
// tracked into the later frames of the default preset (sway, bulge, ovality), each lands where
// the camera sees that material point at that frame.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "acquisition/sim/material_truth.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/true_calibration.h"
#include "analysis/tracking/camera_tracks.h"
#include "analysis/tracking/stereo_tracks.h"
#include "analysis/tracking/surface_strain.h"
#include "core/record/test_record.h"
#include "tests/testing/sim_cache.h"

namespace tubescope {
namespace {

struct MaterialPoint {
  cv::Point pixel;
  double theta = 0., h = 0.;
};

std::optional<MaterialPoint> Seen(const sim::SimCamera& cam, const sim::Specimen& s, cv::Point px,
                                  int r) {
  const auto m = sim::SeenMaterialPoint(cam, s, Eigen::Vector2d(px.x, px.y), r);
  if (!m) return std::nullopt;
  return MaterialPoint{px, m->theta, m->h};
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 1e9 : v[static_cast<std::size_t>(q * (v.size() - 1))];
}

TEST(TrackingRender, MaterialPointsLandWhereTheCameraSeesThemAtEveryFrame) {
  const sim::SimConfig config = testing::ThreeFrameConfig();
  const sim::SimRig rig(config);
  const TestRecord record = TestRecord::Open(testing::ThreeFrameRecord());
  const sim::SimCamera& cam = rig.cameras().at(0);  // pair A: never knocked
  const TrackOptions options;
  const sim::Specimen s0 = rig.SpecimenAt(0);
  std::vector<MaterialPoint> points;
  std::vector<cv::Point> centres;
  for (int y = 40; y < cam.intrinsics.height - 40; y += 24) {
    for (int x = 40; x < cam.intrinsics.width - 40; x += 24) {
      if (auto m = Seen(cam, s0, {x, y}, options.subset_radius)) {
        points.push_back(*m);
        centres.push_back(m->pixel);
      }
    }
  }
  ASSERT_GT(points.size(), 500u);
  CameraTracks tracks(cv::imread(record.frame_image(0, cam.id).string(), cv::IMREAD_GRAYSCALE),
                      centres, options);
  for (int frame = 1; frame < config.frames; ++frame) {
    const sim::Specimen st = rig.SpecimenAt(frame);
    const CameraTrackFrame f = tracks.Next(
        frame, cv::imread(record.frame_image(frame, cam.id).string(), cv::IMREAD_GRAYSCALE));
    ASSERT_EQ(f.points.size(), points.size());
    std::vector<double> errors;
    double largest_motion = 0.;
    const int lost = f.lost;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const TrackedPoint& p = f.points[i];
      if (!p.ok()) continue;
      const Eigen::Vector2d truth = cam.ProjectWorld(st.SurfacePoint(points[i].theta, points[i].h));
      const cv::Point c = points[i].pixel;
      errors.push_back(std::hypot(c.x + p.warp.u - truth.x(), c.y + p.warp.v - truth.y()));
      largest_motion = std::max(largest_motion, std::hypot(truth.x() - c.x, truth.y() - c.y));
    }
    EXPECT_EQ(f.tracked, static_cast<int>(errors.size()));
    EXPECT_GT(f.median_zncc, 0.95);
    const double median = Quantile(errors, 0.5), p95 = Quantile(errors, 0.95);
    std::printf(
        "frame %d: %zu points, %d lost, motion up to %.1f px; error median %.4f px, 95 %% "
        "%.4f px, max %.4f px\n",
        frame, points.size(), lost, largest_motion, median, p95, Quantile(errors, 1.));
    EXPECT_LE(lost, static_cast<int>(points.size() / 100)) << "frame " << frame;
    EXPECT_LT(median, 0.03) << "frame " << frame;
    EXPECT_LT(p95, 0.1) << "frame " << frame;
  }
}

double Rms(const std::vector<double>& v) {
  double s = 0.;
  for (double x : v) s += x * x;
  return v.empty() ? 1e9 : std::sqrt(s / v.size());
}

// The strain of the tracked points at the last frame against the truth at their material
// points: printed per component; the error's RMS bounded.
void ExpectStrainsNearTheTruth(const std::vector<std::optional<Eigen::Vector3d>>& reference,
                               const std::vector<std::optional<Eigen::Vector3d>>& current,
                               const std::vector<MaterialPoint>& points, const sim::Specimen& s0,
                               const sim::Specimen& st) {
  const StrainOptions o;
  const auto strains = SurfaceStrains(reference, current, s0.base_world, s0.axis, o);
  std::vector<double> hoop, axial, shear, truth_hoop;
  int within = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!strains[i].ok) continue;
    const sim::SurfaceStrain t = sim::MaterialStrain(s0, st, points[i].theta, points[i].h);
    hoop.push_back(strains[i].e_hoop - t.e_hoop);
    axial.push_back(strains[i].e_axial - t.e_axial);
    shear.push_back(strains[i].e_shear - t.e_shear);
    truth_hoop.push_back(t.e_hoop);
    within += std::abs(hoop.back()) <= 200e-6 + 0.03 * std::abs(t.e_hoop) &&
              std::abs(axial.back()) <= 200e-6 + 0.03 * std::abs(t.e_axial);
  }
  std::printf(
      "strain (window %.0f mm) at %zu points: error RMS hoop %.0f, axial %.0f, shear %.0f "
      "microstrain (true hoop RMS %.0f); %d within 200 microstrain + 3 %%\n",
      o.window_mm, hoop.size(), 1e6 * Rms(hoop), 1e6 * Rms(axial), 1e6 * Rms(shear),
      1e6 * Rms(truth_hoop), within);
  EXPECT_GT(hoop.size(), points.size() / 2);
  EXPECT_LT(Rms(hoop), 2e-3);
  EXPECT_LT(Rms(axial), 2e-3);
}

// A pair's material points triangulated at every frame: each lies near the true surface where
// that material point is, and its displacement from the reference frame is the true one.
// Pair A's left grid on the three-frame record where the right camera sees the tube within 60°,
// with each point's material coordinates and its cross-pair start from a nominal cylinder.
struct PairGrid {
  std::vector<MaterialPoint> points;
  std::vector<cv::Point> centres;
  std::vector<SubsetWarp> right_start;
};
PairGrid MakePairGrid(const sim::SimConfig& config, const sim::SimRig& rig,
                      const Calibration& cal) {
  const sim::SimCamera& left = rig.cameras().at(0);
  const sim::SimCamera& right = rig.cameras().at(1);
  const sim::Specimen s0 = rig.SpecimenAt(0);
  PairGrid g;
  for (int y = 40; y < left.intrinsics.height - 40; y += 14) {
    for (int x = 40; x < left.intrinsics.width - 40; x += 14) {
      const auto m = Seen(left, s0, {x, y}, 10);
      if (!m) continue;
      const Eigen::Vector3d p = s0.SurfacePoint(m->theta, m->h);
      if (!sim::FacesCamera(right, s0, p, m->h, 60.)) continue;  // grazing for the right
      g.points.push_back(*m);
      g.centres.push_back(m->pixel);
    }
  }
  // The reference frame's right matches start from a cylinder of the nominal diameter (not the
  // true one) on the axis at rest, as the reference frame's cylinder fit would give it.
  g.right_start = RightStartsFromCylinder(*cal.Camera(left.id), *cal.Camera(right.id), g.centres,
                                          s0.base_world, s0.axis,
                                          0.5 * config.nominal_diameter_mm);
  return g;
}

TEST(TrackingRender, APairsMaterialPointsMoveAsTheTrueSurfaceDoes) {
  const sim::SimConfig config = testing::ThreeFrameConfig();
  const sim::SimRig rig(config);
  const Calibration cal = sim::TrueCalibration(rig);
  const TestRecord record = TestRecord::Open(testing::ThreeFrameRecord());
  const sim::SimCamera& left = rig.cameras().at(0);
  const sim::SimCamera& right = rig.cameras().at(1);
  const sim::Specimen s0 = rig.SpecimenAt(0);
  const PairGrid grid = MakePairGrid(config, rig, cal);
  const std::vector<MaterialPoint>& points = grid.points;
  ASSERT_GT(points.size(), 1200u);
  auto image = [&](int frame, const std::string& cam) {
    return cv::imread(record.frame_image(frame, cam).string(), cv::IMREAD_GRAYSCALE);
  };
  StereoTracks tracks(image(0, left.id), image(0, right.id), grid.centres, grid.right_start,
                      *cal.Camera(left.id), *cal.Camera(right.id));
  std::vector<std::optional<Eigen::Vector3d>> reference;
  for (int frame = 0; frame < config.frames; ++frame) {
    const sim::Specimen st = rig.SpecimenAt(frame);
    const StereoTrackFrame f = tracks.Next(frame, image(frame, left.id), image(frame, right.id));
    if (frame == 0) reference = f.world;
    std::vector<double> position, radial, dx, dy, dz;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!f.world[i] || !reference[i]) continue;
      const Eigen::Vector3d truth = st.SurfacePoint(points[i].theta, points[i].h);
      position.push_back((*f.world[i] - truth).norm());
      double th, h;
      radial.push_back(st.Implicit(*f.world[i], &th, &h));
      const Eigen::Vector3d d = (*f.world[i] - *reference[i]) -
                                sim::MaterialDisplacement(s0, st, points[i].theta, points[i].h);
      dx.push_back(d.x());
      dy.push_back(d.y());
      dz.push_back(d.z());
    }
    std::printf(
        "frame %d: %d of %zu points triangulated; position error RMS %.4f mm, max "
        "%.4f mm, off the surface median %+.4f mm; displacement error RMS x %.4f y %.4f "
        "z %.4f mm\n",
        frame, f.tracked, points.size(), Rms(position), Quantile(position, 1.),
        Quantile(radial, 0.5), Rms(dx), Rms(dy), Rms(dz));
    EXPECT_GE(f.tracked, static_cast<int>(0.99 * points.size())) << "frame " << frame;
    if (frame + 1 == config.frames) ExpectStrainsNearTheTruth(reference, f.world, points, s0, st);
    // Positions carry the affine subsets' bias across the pair (on this rig 0.16 mm RMS, the
    // points a median 0.095 mm inside the surface: no curvature correction or second-order shape
    // yet); it is the same at every frame, so the displacements (the bar, 0.05 mm RMS
    // per component) cancel it.
    EXPECT_LT(Rms(position), 0.25) << "frame " << frame;
    for (const auto* c : {&dx, &dy, &dz}) EXPECT_LT(Rms(*c), 0.05) << "frame " << frame;
  }
}

// A reference update to frame 1 chains the points into frame 2 with the displacements of the
// unchained tracks (within the matching's noise); re-anchoring frame 2 against frame 0 returns
// the pair to its first reference with the unchained tracks' positions.
TEST(TrackingRender, AReferenceUpdateChainsThePointsAndReanchoringReturnsToTheFirst) {
  const sim::SimConfig config = testing::ThreeFrameConfig();
  const sim::SimRig rig(config);
  const Calibration cal = sim::TrueCalibration(rig);
  const TestRecord record = TestRecord::Open(testing::ThreeFrameRecord());
  const std::string l = rig.cameras().at(0).id, r = rig.cameras().at(1).id;
  const PairGrid grid = MakePairGrid(config, rig, cal);
  auto image = [&](int frame, const std::string& cam) {
    return cv::imread(record.frame_image(frame, cam).string(), cv::IMREAD_GRAYSCALE);
  };
  StereoTracks direct(image(0, l), image(0, r), grid.centres, grid.right_start, *cal.Camera(l),
                      *cal.Camera(r));
  for (int frame = 0; frame < 2; ++frame) direct.Next(frame, image(frame, l), image(frame, r));
  StereoTracks chained = direct;
  const StereoTrackFrame straight = direct.Next(2, image(2, l), image(2, r));
  chained.Rebase(image(1, l), image(1, r), 1);
  EXPECT_FALSE(chained.at_origin());
  StereoTrackFrame via = chained.Next(2, image(2, l), image(2, r));
  EXPECT_GE(via.tracked, static_cast<int>(0.99 * straight.tracked));
  std::vector<double> apart;
  for (std::size_t i = 0; i < via.world.size(); ++i) {
    if (via.world[i] && straight.world[i]) apart.push_back((*via.world[i] - *straight.world[i]).norm());
  }
  std::printf("chained through frame 1: %d points, %.4f mm RMS from the unchained positions\n",
              via.tracked, Rms(apart));
  EXPECT_LT(Rms(apart), 0.03);
  ASSERT_TRUE(chained.Reanchor(2, image(2, l), image(2, r), via));
  EXPECT_TRUE(chained.at_origin());
  EXPECT_EQ(via.tracked, straight.tracked);
  double worst = 0.;
  for (std::size_t i = 0; i < via.world.size(); ++i) {
    ASSERT_EQ(via.world[i].has_value(), straight.world[i].has_value()) << i;
    if (via.world[i]) worst = std::max(worst, (*via.world[i] - *straight.world[i]).norm());
  }
  EXPECT_LT(worst, 0.005);
}

}  // namespace
}  // namespace tubescope
