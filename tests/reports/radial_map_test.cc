// The unwrapped radial map: a synthetic bump at a known place, and the bulge of a rendered,
// reconstructed frame against the simulator's truth (the bar: peak within 10 mm in
// height and 15° in angle).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "acquisition/sim/true_calibration.h"
#include "analysis/pipeline/frame_pipeline.h"
#include "reports/radial_map_render.h"
#include "tests/reports/synthetic_record.h"
#include "tests/testing/render_frame.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

double AngleDiff(double a, double b) { return std::abs(std::remainder(a - b, 360.)); }

// Cylinder mesh of radius 100 along Y (0..600) with a Gaussian bump (30 mm, 20°).
TriangleMesh BumpedCylinder(double bump_h, double bump_deg, double amp) {
  return testing::BulgedCylinderMesh(100., amp, bump_h, bump_deg, 360, 300, 600., 30., 20.);
}

TEST(RadialMap, FindsASyntheticBumpAndColoursIt) {
  const TriangleMesh mesh = BumpedCylinder(200., 300., 3.);
  const RadialMap map = UnwrapMesh(mesh);
  ASSERT_EQ(map.cols, 90);
  const BulgePeak peak = FindBulgePeak(map);
  ASSERT_TRUE(peak.ok);
  EXPECT_NEAR(peak.height_mm, 200., 5.);
  EXPECT_LT(AngleDiff(peak.angle_deg, 300.), 5.);
  EXPECT_NEAR(peak.amplitude_mm, 3., 0.5);

  const cv::Mat img = RenderRadialMap(map, 3., peak);
  testing::TempDir dir;
  WritePng(dir / "map.png", img);
  const cv::Mat back = cv::imread((dir / "map.png").string());
  ASSERT_EQ(back.size(), img.size());
  // The plot area starts at (70, 56); 3 px per 4° column, cell height per 5 mm row.
  const int cell_h = std::max(1, 600 / map.rows);
  auto pixel = [&](double angle, double h) {
    const int x = 70 + static_cast<int>(angle / 4. * 3.) + 1;
    const int y =
        56 + (map.rows - 1 - static_cast<int>((h - map.height0_mm) / 5.)) * cell_h + cell_h / 2;
    return back.at<cv::Vec3b>(y, x);
  };
  const cv::Vec3b at_bump = pixel(300., 200.), far = pixel(120., 450.);
  EXPECT_GT(at_bump[2], at_bump[0] + 100) << "bump not red: " << at_bump;
  EXPECT_GT(far[0], 230);  // white-ish away from it
  EXPECT_GT(far[2], 230);
  EXPECT_LT(std::abs(far[0] - far[2]), 20);
}

TEST(RadialMap, BulgeOfAReconstructedFrameMatchesTheTruth) {
  const sim::SimRig rig(sim::Preset("default"));
  const int frame = 11;  // the bulge at its largest
  const PreparedCalibration cal(sim::TrueCalibration(rig), rig.rig());
  const FrameResult first = ProcessFrame(testing::RenderFrame(rig, 0), cal, rig.rig());
  const FrameResult out = ProcessFrame(testing::RenderFrame(rig, frame), cal, rig.rig());
  ASSERT_TRUE(out.corrected.mesh.ok) << out.corrected.mesh.message;
  // Deviations from the first frame's cylinder (the deformation reference).
  const TriangleMesh mesh =
      InReferenceFrame(out.corrected.mesh.mesh, out.corrected.frame, first.corrected.frame,
                       first.corrected.cylinder.radius_mm);
  RadialMapOptions o;
  o.min_height_mm = 20.;  // the mesh's trimmed lower border
  const RadialMap map = UnwrapMesh(mesh, o);
  const BulgePeak peak = FindBulgePeak(map);
  ASSERT_TRUE(peak.ok);
  const sim::Deformation d = rig.DeformationAt(frame);
  const double truth_deg = d.bulge_angle_rad * 180. / M_PI;
  std::printf("peak %+.2f mm at %.1f mm, %.1f deg; truth %.2f mm at %.1f mm, %.1f deg\n",
              peak.amplitude_mm, peak.height_mm, peak.angle_deg, d.bulge_amplitude_mm,
              d.bulge_height_mm, truth_deg);
  EXPECT_NEAR(peak.height_mm, d.bulge_height_mm, 10.);
  EXPECT_LT(AngleDiff(peak.angle_deg, truth_deg), 15.);
  // The 5x5-bin mean at the peak (20° x 25 mm) is a little below the point amplitude.
  EXPECT_GT(peak.amplitude_mm, 0.7 * d.bulge_amplitude_mm);
  EXPECT_LT(peak.amplitude_mm, 1.1 * d.bulge_amplitude_mm);
}

}  // namespace
}  // namespace tubescope
