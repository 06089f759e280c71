// VTK offscreen rendering of a mesh coloured by radial deviation (runs under xvfb-run in
// ctest): the pixels at a known bump are on the positive (red) side of the map, elsewhere
// near the map's neutral grey-white.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>

#include "core/util/error.h"
#include "reports/deformation_render.h"

namespace tubescope {
namespace {

// Cylinder r = 100 along Y (0..600) with a 4 mm Gaussian bump at h = 300 facing +Z (front).
TriangleMesh FrontBump() {
  TriangleMesh m;
  const int n = 240, rings = 150;
  for (int r = 0; r <= rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const double t = 2. * M_PI * i / n, h = 600. * r / rings;
      const double da = std::remainder(t * 180. / M_PI - 90., 360.);
      const double dev = 4. * std::exp(-0.5 * ((h - 300.) / 40.) * ((h - 300.) / 40.) -
                                       0.5 * (da / 25.) * (da / 25.));
      m.vertices.emplace_back((100. + dev) * std::cos(t), h, (100. + dev) * std::sin(t));
      m.deviation_mm.push_back(static_cast<float>(dev));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const int a = r * n + i, b = r * n + (i + 1) % n;
      m.faces.emplace_back(a, a + n, b);
      m.faces.emplace_back(b, a + n, b + n);
    }
  }
  return m;
}

TEST(DeformationRender, BumpIsRedOnTheFrontAndNeutralElsewhere) {
  DeformationRenderOptions o;
  o.width = 400;
  o.height = 400;
  o.range_mm = 4.;
  o.sections_mm = {150., 450.};
  o.caption = "test";
  const cv::Mat front = RenderDeformationView(FrontBump(), View::kFront, o);
  ASSERT_EQ(front.rows, 400);
  ASSERT_EQ(front.cols, 400);
  // Orthographic, parallel scale 0.55 * 600 = 330 mm per half height: h = 300 is the centre
  // row, h = 80 lies (300 - 80) / 330 * 200 = 133 px below it.
  const cv::Vec3b bump = front.at<cv::Vec3b>(200, 200), low = front.at<cv::Vec3b>(333, 200);
  const cv::Vec3b background = front.at<cv::Vec3b>(200, 15);
  std::printf("bump BGR %d %d %d, low %d %d %d, background %d %d %d\n", bump[0], bump[1], bump[2],
              low[0], low[1], low[2], background[0], background[1], background[2]);
  EXPECT_GT(bump[2], bump[0] + 80);          // red
  EXPECT_LT(std::abs(low[2] - low[0]), 40);  // neutral
  EXPECT_GT(low[1], 120);
  EXPECT_EQ(background, cv::Vec3b(255, 255, 255));
  // From the back the bump is hidden: no strongly red pixel in the middle of the mesh.
  const cv::Mat back = RenderDeformationView(FrontBump(), View::kBack, o);
  const cv::Vec3b b = back.at<cv::Vec3b>(200, 200);
  EXPECT_LT(std::abs(b[2] - b[0]), 40);
  const TriangleMesh mesh = FrontBump();
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat sheet = RenderDeformationSheet(mesh, o);
  std::printf("five views of a %zu-face mesh: %.2f s\n", mesh.faces.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_EQ(sheet.cols, 5 * 400);
  if (const char* keep = std::getenv("TUBESCOPE_KEEP_RENDERINGS")) {
    cv::imwrite(std::string(keep) + "/deformation_sheet.png", sheet);
  }
}

}  // namespace
}  // namespace tubescope

namespace tubescope {
namespace {

TEST(DeformationRender, WithoutADisplayItSaysSoInsteadOfAborting) {
  const char* d = std::getenv("DISPLAY");
  const std::string saved = d ? d : "";
  unsetenv("DISPLAY");
  try {
    RenderDeformationView(FrontBump(), View::kFront, {});
    ADD_FAILURE() << "no error without a display";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("xvfb-run"), std::string::npos) << e.what();
  }
  if (!saved.empty()) setenv("DISPLAY", saved.c_str(), 1);
}

}  // namespace
}  // namespace tubescope
