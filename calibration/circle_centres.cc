#include "calibration/circle_centres.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>

namespace tubescope {

namespace {

// Normalized image coordinates (x/z, y/z) through the lens to pixels.
std::vector<cv::Point2d> ToPixels(const std::vector<cv::Point3d>& rays, const cv::Mat& K,
                                  const cv::Mat& D) {
  std::vector<cv::Point2d> px;
  cv::projectPoints(rays, cv::Vec3d(0., 0., 0.), cv::Vec3d(0., 0., 0.), K, D, px);
  return px;
}

}  // namespace

std::vector<cv::Point2d> CircleCentreOffsets(const std::vector<cv::Point3f>& centres,
                                             double diameter_mm, const cv::Mat& K,
                                             const cv::Mat& D,
                                             const Eigen::Isometry3d& T_cam_board) {
  // The board plane's homography to normalized image coordinates: [r1 r2 t].
  Eigen::Matrix3d H;
  H.col(0) = T_cam_board.linear().col(0);
  H.col(1) = T_cam_board.linear().col(1);
  H.col(2) = T_cam_board.translation();
  const Eigen::Matrix3d Hinv = H.inverse();
  const double r2 = 0.25 * diameter_mm * diameter_mm;
  std::vector<cv::Point3d> ellipse, centre;
  for (const cv::Point3f& c : centres) {
    Eigen::Matrix3d C;  // the disc's rim: (x - cx)^2 + (y - cy)^2 = r^2
    C << 1., 0., -c.x, 0., 1., -c.y, -c.x, -c.y, c.x * c.x + c.y * c.y - r2;
    const Eigen::Matrix3d image = Hinv.transpose() * C * Hinv;
    const Eigen::Vector3d e = image.inverse() * Eigen::Vector3d::UnitZ();  // the pole of infinity
    const Eigen::Vector3d p = H * Eigen::Vector3d(c.x, c.y, 1.);
    ellipse.emplace_back(e.x() / e.z(), e.y() / e.z(), 1.);
    centre.emplace_back(p.x() / p.z(), p.y() / p.z(), 1.);
  }
  const std::vector<cv::Point2d> a = ToPixels(ellipse, K, D), b = ToPixels(centre, K, D);
  std::vector<cv::Point2d> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] - b[i];
  return out;
}

double CorrectCircleCentres(ViewPoints* view, double diameter_mm, const cv::Mat& K,
                            const cv::Mat& D) {
  const std::vector<cv::Point2f> detected = view->image;
  double largest = 0.;
  for (int round = 0; round < 2; ++round) {
    const BoardPose pose = PoseFromBoard(*view, K, D);
    const std::vector<cv::Point2d> off =
        CircleCentreOffsets(view->object, diameter_mm, K, D, pose.T_world_cam.inverse());
    largest = 0.;
    for (std::size_t i = 0; i < detected.size(); ++i) {
      view->image[i] = cv::Point2f(static_cast<float>(detected[i].x - off[i].x),
                                   static_cast<float>(detected[i].y - off[i].y));
      largest = std::max(largest, std::hypot(off[i].x, off[i].y));
    }
  }
  return largest;
}

}  // namespace tubescope
