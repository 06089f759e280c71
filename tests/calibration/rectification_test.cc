// The pair rectification keeps the specimen in view also behind strongly distorted lenses.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cstdio>

#include "acquisition/sim/rig_family.h"
#include "acquisition/sim/sim_config.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/true_calibration.h"
#include "calibration/calibration.h"
#include "calibration/rectification.h"

namespace tubescope {
namespace {

// Where a world point appears in a pair's rectified left image.
cv::Point2d Rectified(const Calibration& cal, const PairCalibration& pc, const Eigen::Vector3d& X) {
  const Eigen::Vector3d c = cal.Camera(pc.left)->T_world_cam.inverse() * X;
  const cv::Mat p = pc.P1.colRange(0, 3) * pc.R1 * (cv::Mat_<double>(3, 1) << c.x(), c.y(), c.z());
  return {p.at<double>(0) / p.at<double>(2), p.at<double>(1) / p.at<double>(2)};
}

// OpenCV's own rectification of a pair (valid pixels only), as RectifyPair starts from.
Rectification OpenCVs(const Calibration& cal, const PairCalibration& pc) {
  const CameraCalibration& l = *cal.Camera(pc.left);
  const CameraCalibration& r = *cal.Camera(pc.right);
  Rectification o;
  cv::stereoRectify(l.K, l.dist, r.K, r.dist, l.image_size, RotationCv(pc.T_right_left),
                    TranslationCv(pc.T_right_left), o.R1, o.R2, o.P1, o.P2, o.Q,
                    cv::CALIB_ZERO_DISPARITY, 0.);
  return o;
}

// Every pair's rectification is OpenCV's own.
void ExpectOpenCVs(const Calibration& cal, const std::string& name) {
  for (const PairCalibration& pc : cal.pairs) {
    const Rectification o = OpenCVs(cal, pc);
    EXPECT_EQ(cv::norm(o.P1, pc.P1, cv::NORM_INF), 0.) << name << " " << pc.id;
    EXPECT_EQ(cv::norm(o.Q, pc.Q, cv::NORM_INF), 0.) << name << " " << pc.id;
  }
}

TEST(Rectification, TheSpecimenStaysInViewBehindAStronglyDistortedLens) {
  // Drawn rig 1003: k1 -0.18, k3 -0.08; OpenCV's valid region collapses for pair B.
  const sim::SimRig rig(sim::DrawnRig(1003));
  const Calibration cal = sim::TrueCalibration(rig);
  const Specimen& s = rig.rig().specimen;
  for (const PairCalibration& pc : cal.pairs) {
    const CameraCalibration& l = *cal.Camera(pc.left);
    const double zoom = pc.P1.at<double>(0, 0) / l.K.at<double>(0, 0);
    std::printf("pair %s: rectified zoom %.3f (OpenCV's %.3f)\n", pc.id.c_str(), zoom,
                OpenCVs(cal, pc).P1.at<double>(0, 0) / l.K.at<double>(0, 0));
    EXPECT_LE(zoom, kMaxRectifiedZoom) << pc.id;
    for (double h : s.sections_mm) {
      const cv::Point2d p = Rectified(cal, pc, s.base_point_world + h * s.up_world);
      EXPECT_TRUE(p.x > 0 && p.y > 0 && p.x < l.image_size.width && p.y < l.image_size.height)
          << pc.id << " section " << h << " at " << p;
    }
  }
}

TEST(Rectification, IsOpenCVsOnEveryNamedPreset) {
  for (const std::string& name : sim::PresetNames()) {
    if (name == "drawn") continue;
    const sim::SimRig rig(sim::Preset(name));
    const Calibration cal = sim::TrueCalibration(rig);
    ExpectOpenCVs(cal, name);
  }
}

}  // namespace
}  // namespace tubescope
