// Perspective correction of circle-grid centres: an asymmetric circle grid rendered by exact
// area integration (4 x 4 samples per pixel, each mapped onto the board plane through the
// camera) at a 40 degree tilt, detected as calibrate detects it. Blob detection finds each
// disc's ellipse centre, offset from the image of the disc's centre by ~0.05 px the same way
// over the view; CircleCentreOffsets (from the exact pose) and CorrectCircleCentres (from the
// view's own PnP pose) remove it. Measured when written: mean error (+0.048, +0.004) px, RMS
// 0.036 px -> (-0.002, +0.001) px, RMS 0.010 px (both poses).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "calibration/board_detection.h"
#include "calibration/circle_centres.h"
#include "core/record/board_layout.h"

namespace tubescope {
namespace {

const Board kBoard{BoardType::kCirclesAsymmetric, 4, 11, 20., 0., 12.};

struct View {
  cv::Mat K = (cv::Mat_<double>(3, 3) << 1000., 0., 400., 0., 1000., 300., 0., 0., 1.);
  cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  Eigen::Isometry3d T_cam_board = Eigen::Isometry3d::Identity();
};

// White board, black discs; each pixel the mean of 4 x 4 rays cut with the board's plane.
cv::Mat Render(const View& v) {
  const std::vector<Eigen::Vector3d> centres = BoardPoints(kBoard);
  const double r = 0.5 * kBoard.circle_diameter_mm;
  const Eigen::Matrix3d Kinv = [&] {
    Eigen::Matrix3d k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) k(i, j) = v.K.at<double>(i, j);
    return Eigen::Matrix3d(k.inverse());
  }();
  const Eigen::Isometry3d T_board_cam = v.T_cam_board.inverse();
  const Eigen::Vector3d o = T_board_cam.translation();
  cv::Mat img(600, 800, CV_8U);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      int dark = 0;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const Eigen::Vector3d ray =
              T_board_cam.linear() * (Kinv * Eigen::Vector3d(x - 0.375 + 0.25 * sx,
                                                             y - 0.375 + 0.25 * sy, 1.));
          const Eigen::Vector3d p = o - o.z() / ray.z() * ray;  // on z = 0
          for (const Eigen::Vector3d& c : centres) {
            if ((p - c).head<2>().squaredNorm() < r * r) {
              ++dark;
              break;
            }
          }
        }
      }
      img.at<unsigned char>(y, x) = static_cast<unsigned char>(std::lround(220. - 190. * dark / 16.));
    }
  }
  return img;
}

struct Errors {
  cv::Point2d mean;
  double rms = 0.;
};

Errors Against(const std::vector<cv::Point2f>& found, const std::vector<cv::Point2d>& truth) {
  Errors e;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const cv::Point2d d(found[i].x - truth[i].x, found[i].y - truth[i].y);
    e.mean += d;
    e.rms += d.dot(d);
  }
  const double n = static_cast<double>(found.size());
  e.mean *= 1. / n;
  e.rms = std::sqrt(e.rms / (2. * n));
  return e;
}

TEST(CircleCentres, PerspectiveCorrectionRemovesTheEllipseCentresOffset) {
  View v;
  v.T_cam_board.linear() = Eigen::AngleAxisd(40. * M_PI / 180., Eigen::Vector3d::UnitY()).toRotationMatrix();
  // The board's middle on the optical axis, 600 mm away.
  v.T_cam_board.translation() = Eigen::Vector3d(0., 0., 600.) - v.T_cam_board.linear() * Eigen::Vector3d(70., 50., 0.);
  const cv::Mat img = Render(v);
  const Detection d = DetectBoard(img, kBoard, DetectionOptions{});
  ASSERT_TRUE(d.ok) << d.message;
  const std::vector<cv::Point3f> object = DetectedObjectPoints(d, kBoard);
  std::vector<cv::Point3d> cam;
  for (const cv::Point3f& p : object) {
    const Eigen::Vector3d q = v.T_cam_board * Eigen::Vector3d(p.x, p.y, p.z);
    cam.emplace_back(q.x(), q.y(), q.z());
  }
  std::vector<cv::Point2d> truth;
  cv::projectPoints(cam, cv::Vec3d(0., 0., 0.), cv::Vec3d(0., 0., 0.), v.K, v.D, truth);

  const Errors raw = Against(d.points, truth);
  const auto off = CircleCentreOffsets(object, kBoard.circle_diameter_mm, v.K, v.D, v.T_cam_board);
  std::vector<cv::Point2f> exact = d.points;
  for (std::size_t i = 0; i < exact.size(); ++i) exact[i] -= cv::Point2f(off[i]);
  const Errors fixed = Against(exact, truth);
  ViewPoints view{"tilted", object, d.points};
  const double largest = CorrectCircleCentres(&view, kBoard.circle_diameter_mm, v.K, v.D);
  const Errors own = Against(view.image, truth);

  std::printf("circle centres (%zu), error mean / RMS: detected (%+.4f, %+.4f) / %.4f px; "
              "corrected with the exact pose (%+.4f, %+.4f) / %.4f px; with the view's PnP pose "
              "(%+.4f, %+.4f) / %.4f px (largest correction %.3f px)\n",
              d.points.size(), raw.mean.x, raw.mean.y, raw.rms, fixed.mean.x, fixed.mean.y,
              fixed.rms, own.mean.x, own.mean.y, own.rms, largest);
  EXPECT_GT(std::hypot(raw.mean.x, raw.mean.y), 0.02);  // the bias is there to remove
  EXPECT_LT(std::hypot(fixed.mean.x, fixed.mean.y), 0.25 * std::hypot(raw.mean.x, raw.mean.y));
  EXPECT_LT(std::hypot(own.mean.x, own.mean.y), 0.25 * std::hypot(raw.mean.x, raw.mean.y));
  EXPECT_LT(own.rms, raw.rms);
  double most = 0.;
  for (const cv::Point2d& o : off) most = std::max(most, std::hypot(o.x, o.y));
  EXPECT_NEAR(largest, most, 0.01);  // the PnP pose's correction is the exact pose's
}

TEST(CircleCentres, AFrontoParallelBoardNeedsNoCorrection) {
  View v;
  v.T_cam_board.translation() = Eigen::Vector3d(-70., -50., 600.);
  const auto off = CircleCentreOffsets(BoardObjectPoints(kBoard), kBoard.circle_diameter_mm, v.K,
                                       v.D, v.T_cam_board);
  for (const cv::Point2d& o : off) EXPECT_LT(std::hypot(o.x, o.y), 1e-9);
}

}  // namespace
}  // namespace tubescope
