// Real data: the mug in PCL's tutorial scene (tests/data/clouds). PCL's cylinder
// segmentation tutorial reports radius 0.0396354 m (suggested tolerance 0.035-0.045 m) and
// axis direction ~ +-(0.205, -0.722, -0.661) (SOURCE.md), which is 14 deg off its own table
// normal; a mug standing on the table has its axis along that normal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "analysis/cloud/cloud_io.h"
#include "analysis/fit/cylinder_search.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;
const fs::path kMug =
    fs::path(TUBESCOPE_TEST_DATA_DIR) / "clouds" / "table_scene_mug_stereo_textured.pcd";

TEST(MugScene, CylinderFitFindsTheMug) {
  ASSERT_TRUE(fs::exists(kMug)) << "no " << kMug;
  // Millimetres; the tutorial's pass-through z in [0, 1.5 m].
  std::vector<Eigen::Vector3f> pts;
  for (const auto& p : LoadCloud(kMug, 1000.)) {
    if (p.z() >= 0.f && p.z() <= 1500.f) pts.push_back(p);
  }
  EXPECT_NEAR(static_cast<double>(pts.size()), 139897., 1500.);
  CylinderSearchOptions o;  // the tutorial's parameters, in mm
  o.plane_threshold = 30.;
  o.cylinder_threshold = 50.;
  o.max_radius = 100.;
  o.fit.huber_mm = 2.;
  o.fit.trim_floor_mm = 3.;
  const CylinderSearch s = FindCylinder(pts, o);
  ASSERT_TRUE(s.ok) << "plane " << s.plane_inliers << " cylinder " << s.cylinder_inliers
                    << " ransac r " << s.ransac_radius << ": " << s.fit.message;
  const Eigen::Vector3d tutorial_axis = Eigen::Vector3d(0.20495, -0.721649, -0.661225).normalized();
  const double angle =
      std::acos(std::min(1., std::abs(s.fit.axis.dot(tutorial_axis)))) * 180. / M_PI;
  // The mug stands on the table: its axis should be the table's normal (tutorial's plane).
  const Eigen::Vector3d table_normal = Eigen::Vector3d(-0.0161854, 0.837724, 0.545855).normalized();
  const double tilt = std::acos(std::min(1., std::abs(s.fit.axis.dot(table_normal)))) * 180. / M_PI;
  const double tutorial_tilt =
      std::acos(std::min(1., std::abs(tutorial_axis.dot(table_normal)))) * 180. / M_PI;
  std::printf("axis %.1f deg from the table normal (the tutorial's axis: %.1f deg)\n", tilt,
              tutorial_tilt);
  std::printf(
      "plane inliers %zu, cylinder inliers %zu, RANSAC radius %.2f mm, fitted radius %.2f "
      "mm (rms %.2f mm, %zu points), axis %.1f deg from the tutorial's\n",
      s.plane_inliers, s.cylinder_inliers, s.ransac_radius, s.fit.radius_mm, s.fit.rms_mm,
      s.fit.points_used, angle);
  EXPECT_GT(s.fit.radius_mm, 35.);
  EXPECT_LT(s.fit.radius_mm, 45.);
  // The tutorial's own RANSAC axis is 14 deg off the table normal ("the cylindrical model is
  // not perfect due to the presence of noise"), so we check against the table instead.
  EXPECT_LT(tilt, 3.);
  EXPECT_NEAR(static_cast<double>(s.plane_inliers), 117410., 11741.);
}

TEST(CloudIo, UnknownFormatAndMissingFileNameTheFile) {
  try {
    LoadCloud("/tmp/nothing.xyz");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing.xyz"), std::string::npos);
  }
  EXPECT_THROW(LoadCloud("/no/such/cloud.pcd"), InputError);
}

}  // namespace
}  // namespace tubescope
