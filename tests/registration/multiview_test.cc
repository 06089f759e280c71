// Registration toolkit, seed 001 parts: LUM / ELCH loop closure on a loop of views with injected
// pose noise, colour-assisted ICP where geometry alone cannot fix the pose, and the
// evaluation of a model against a solid of known shape (paper Table 4).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/record/pose.h"
#include "core/util/error.h"
#include "registration/icp.h"
#include "registration/multiview.h"
#include "registration/solid_model.h"
#include "tests/registration/registration_scenes.h"

namespace tubescope {
namespace {

struct LoopCase {
  double angle_deg, translation_mm;
  bool drift;
};

TEST(Loop, LumRemovesMostOfTheInjectedPoseError) {
  for (const LoopCase& c : {LoopCase{3., 10., false}, LoopCase{10., 30., false},
                            LoopCase{60., 50., false}, LoopCase{8., 40., true}}) {
    testing::LoopSceneOptions o;
    o.views = 8;
    o.noise_angle_deg = c.angle_deg;
    o.noise_translation_mm = c.translation_mm;
    o.drift = c.drift;
    const testing::LoopScene scene = testing::MakeLoopScene(o);
    double a0 = 0., t0 = 0., a1 = 0., t1 = 0.;
    testing::LoopError(scene.views.T_global_view, scene.truth, &a0, &t0);
    const LoopResult r = RefineViews(scene.views, {LoopMethod::kLum, 30, 1e-7});
    testing::LoopError(r.T_global_view, scene.truth, &a1, &t1);
    std::printf(
        "LUM, %d views, noise %.0f deg / %.0f mm%s: error %.3f deg / %.2f mm -> "
        "%.4f deg / %.3f mm; match RMS %.2f -> %.2f mm; %.2f s\n",
        o.views, c.angle_deg, c.translation_mm, c.drift ? " (drift)" : "", a0, t0, a1, t1,
        r.rms_before_mm, r.rms_after_mm, r.seconds);
    EXPECT_LE(a1, 0.1 * a0) << c.angle_deg;
    EXPECT_LE(t1, 0.1 * t0) << c.translation_mm;
    EXPECT_LT(r.rms_after_mm, 1.);  // the matched points' noise is 0.3 mm per view
  }
}

TEST(Loop, ElchSpreadsTheLoopClosingErrorOfADrift) {
  testing::LoopSceneOptions o;
  o.views = 8;
  o.noise_angle_deg = 2.;
  o.noise_translation_mm = 20.;
  o.drift = true;
  const testing::LoopScene scene = testing::MakeLoopScene(o);
  double a0 = 0., t0 = 0., a1 = 0., t1 = 0.;
  testing::LoopError(scene.views.T_global_view, scene.truth, &a0, &t0);
  const LoopResult r = RefineViews(scene.views, {LoopMethod::kElch});
  testing::LoopError(r.T_global_view, scene.truth, &a1, &t1);
  std::printf(
      "ELCH, drift 2 deg / 20 mm: error %.3f deg / %.2f mm -> %.3f deg / %.2f mm; "
      "match RMS %.2f -> %.2f mm\n",
      a0, t0, a1, t1, r.rms_before_mm, r.rms_after_mm);
  // ELCH only distributes the closing link's error by graph distance, so it cannot be exact
  // for a random walk; it must still close the loop better than it was.
  EXPECT_LT(r.rms_after_mm, r.rms_before_mm);
  EXPECT_LT(t1, t0);
}

TEST(Loop, BadGraphsAreNamed) {
  testing::LoopSceneOptions o;
  o.views = 4;
  testing::LoopScene scene = testing::MakeLoopScene(o);
  MultiView bad = scene.views;
  bad.links.push_back({1, 9, {{0, 0}}});
  try {
    RefineViews(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1 -> 9"), std::string::npos) << e.what();
  }
  MultiView open = scene.views;
  open.links.pop_back();  // no (last -> 0) link
  EXPECT_THROW(RefineViews(open, {LoopMethod::kElch}), Error);
  EXPECT_EQ(ParseLoopMethod("elch"), LoopMethod::kElch);
  EXPECT_THROW(ParseLoopMethod("g2o"), Error);
}

TEST(ColourIcp, FixesARotationThatGeometryCannotSee) {
  // A labelled can turned 6 degrees about its own axis and moved 3 mm: its shape is the same
  // after any turn about the axis, only the label shows the turn.
  Solid can;
  can.kind = Solid::Kind::kCylinder;
  can.diameter_mm = 100.;
  can.height_mm = 120.;
  std::mt19937 rng(3);
  const testing::TexturedCloud design = testing::TexturedSolid(can, 2., 0., 0., rng);
  testing::TexturedCloud scan = testing::TexturedSolid(can, 2.3, 0.3, 0.02, rng);
  Eigen::Isometry3d T_scan_design = Eigen::Isometry3d::Identity();
  T_scan_design.linear() =
      Eigen::AngleAxisd(6. * M_PI / 180., Eigen::Vector3d::UnitY()).toRotationMatrix();
  T_scan_design.translation() = Eigen::Vector3d(2., -1., 2.);
  scan.points = Transformed(scan.points, T_scan_design);
  for (IcpFlavour f : AllIcpFlavours()) {
    IcpOptions o;
    o.flavour = f;
    o.max_correspondence_mm = 30.;
    o.max_iterations = 100;
    o.downsample_mm = 3.;
    const IcpResult r = AlignIcp(scan.points, design.points, Eigen::Isometry3d::Identity(), o,
                                 scan.colours, design.colours);
    double da = 0., dt = 0.;
    {
      const PoseDelta delta = PoseDifference(T_scan_design.inverse(), r.T_design_scan);
      da = delta.degrees;
      dt = delta.millimetres;
    }
    std::printf("%-15s error %.3f deg, %.3f mm, %d iterations, %.2f s\n", ToString(f).c_str(), da,
                dt, r.iterations, r.seconds);
    EXPECT_GT(r.iterations, 0);
    if (NeedsColour(f)) {
      EXPECT_LT(da, 0.5) << ToString(f);
      EXPECT_LT(dt, 0.5) << ToString(f);
    } else {
      EXPECT_GT(da, 3.) << ToString(f) << ": geometry alone should not see the turn";
    }
  }
  IcpOptions o;
  o.flavour = IcpFlavour::kColour;
  EXPECT_THROW(AlignIcp(scan.points, design.points, Eigen::Isometry3d::Identity(), o), Error);
  EXPECT_EQ(ParseIcpFlavour("colour+normals"), IcpFlavour::kColourNormals);
}

TEST(SolidModel, DistancesAndTheTable4Evaluation) {
  const Solid box = ParseSolid("box:150,100,60");
  EXPECT_NEAR(SurfaceDistance(box, {0., 0., 0.}), 30., 1e-12);   // inside: nearest face
  EXPECT_NEAR(SurfaceDistance(box, {80., 0., 0.}), 5., 1e-12);   // outside a face
  EXPECT_NEAR(SurfaceDistance(box, {78., 54., 0.}), 5., 1e-12);  // outside an edge
  const Solid can = ParseSolid("cylinder:100,120");
  EXPECT_NEAR(SurfaceDistance(can, {0., 0., 45.}), 5., 1e-12);
  EXPECT_NEAR(SurfaceDistance(can, {0., 64., 0.}), 4., 1e-12);
  EXPECT_THROW(ParseSolid("box:1,2"), Error);
  EXPECT_THROW(ParseSolid("sphere:3"), Error);
  // A registered model = the solid's surface with 0.5 mm noise, somewhere else in space.
  std::mt19937 rng(4);
  for (const Solid& s : {box, can}) {
    testing::TexturedCloud model = testing::TexturedSolid(s, 2., 0.5, 0., rng);
    const Eigen::Isometry3d where = testing::RandomMotion(4., 300., rng);
    model.points = Transformed(model.points, where);
    const SolidEvaluation ev =
        EvaluateAgainstSolid(model.points, s, where.inverse() * testing::RandomMotion(2., 5., rng));
    std::printf("%s: RMSE %.3f mm, max %.3f mm over %zu points\n", ToString(s).c_str(), ev.rmse_mm,
                ev.max_mm, ev.points);
    // Noise 0.5 mm per axis: about 0.5 mm along the surface normal (less near edges, where the
    // nearest face may be another one).
    EXPECT_NEAR(ev.rmse_mm, 0.5, 0.1);
    EXPECT_LT(ev.max_mm, 3.);
  }
}

}  // namespace
}  // namespace tubescope
