#include "acquisition/sim/sim_camera.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace tubescope::sim {
namespace {

Intrinsics Lens() {
  return Intrinsics{
      1600, 1200, 1512.3, 1513.1, 806.2, 593.7, {-0.11, 0.17, 0.0006, -0.0004, -0.06}};
}

TEST(SimCamera, ProjectMatchesOpenCV) {
  const Intrinsics in = Lens();
  cv::Mat K, dist(1, 5, CV_64F, const_cast<double*>(in.dist.data()));
  cv::eigen2cv(in.K(), K);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 50; ++i) {
    pts.emplace_back(-300. + 12. * i, -200. + 9. * i, 800. + 5. * i);
  }
  std::vector<cv::Point2d> cv_px;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, cv_px);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d px = in.Project({pts[i].x, pts[i].y, pts[i].z});
    EXPECT_NEAR(px.x(), cv_px[i].x, 1e-9);
    EXPECT_NEAR(px.y(), cv_px[i].y, 1e-9);
  }
}

TEST(SimCamera, PixelRayInvertsProjectionExactly) {
  const Intrinsics in = Lens();
  double worst = 0.;
  for (double v = 0.; v < in.height; v += 37.3) {
    for (double u = 0.; u < in.width; u += 41.7) {
      const Eigen::Vector3d ray = in.PixelRay({u, v});
      const Eigen::Vector2d back = in.Project(ray * 1000.);
      worst = std::max(worst, (back - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, 1e-9) << "pixels";
}

TEST(SimCamera, LookAtAxes) {
  const Eigen::Isometry3d T = LookAt({0., 0., -1000.}, {0., 0., 0.}, {0., 1., 0.});
  EXPECT_TRUE(T.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  const Eigen::Isometry3d T2 = LookAt({1000., 0., 0.}, {0., 0., 0.}, {0., 1., 0.});
  EXPECT_TRUE(T2.linear().col(2).isApprox(Eigen::Vector3d(-1., 0., 0.), 1e-12));
  EXPECT_NEAR(T2.linear().determinant(), 1., 1e-12);
}

}  // namespace
}  // namespace tubescope::sim
