#include "calibration/rectification.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>

#include "calibration/calibration.h"

namespace tubescope {
namespace {

// Where the image centre's ray of a camera (K) lands in the rectified frame (R), as the
// normalized coordinates x/z, y/z.
cv::Point2d CentreRay(const cv::Mat& K, const cv::Mat& R, cv::Size size) {
  const cv::Mat ray = R * K.inv() * (cv::Mat_<double>(3, 1) << 0.5 * (size.width - 1),
                                     0.5 * (size.height - 1), 1.);
  return {ray.at<double>(0) / ray.at<double>(2), ray.at<double>(1) / ray.at<double>(2)};
}

// P1, P2 and Q with focal length f, both image centres' rays near the rectified centre.
void UnzoomedProjection(const cv::Mat& K1, const cv::Mat& K2, cv::Size size, Rectification& r) {
  const double f = 0.25 * (K1.at<double>(0, 0) + K1.at<double>(1, 1) + K2.at<double>(0, 0) +
                           K2.at<double>(1, 1));
  const cv::Point2d a = CentreRay(K1, r.R1, size), b = CentreRay(K2, r.R2, size);
  const double cx = 0.5 * (size.width - 1) - f * 0.5 * (a.x + b.x);
  const double cy = 0.5 * (size.height - 1) - f * 0.5 * (a.y + b.y);
  const double tx = r.P2.at<double>(0, 3) / r.P2.at<double>(0, 0);  // the rectified baseline
  r.P1 = (cv::Mat_<double>(3, 4) << f, 0., cx, 0., 0., f, cy, 0., 0., 0., 1., 0.);
  r.P2 = r.P1.clone();
  r.P2.at<double>(0, 3) = f * tx;
  r.Q = (cv::Mat_<double>(4, 4) << 1., 0., 0., -cx, 0., 1., 0., -cy, 0., 0., 0., f, 0., 0.,
         -1. / tx, 0.);
}

}  // namespace

Rectification RectifyPair(const cv::Mat& K1, const cv::Mat& D1, const cv::Mat& K2,
                          const cv::Mat& D2, cv::Size size, const Eigen::Isometry3d& T_right_left) {
  Rectification r;
  cv::stereoRectify(K1, D1, K2, D2, size, RotationCv(T_right_left), TranslationCv(T_right_left),
                    r.R1, r.R2, r.P1, r.P2, r.Q, cv::CALIB_ZERO_DISPARITY, 0.);
  const double own = std::max({K1.at<double>(0, 0), K1.at<double>(1, 1), K2.at<double>(0, 0),
                               K2.at<double>(1, 1)});
  if (r.P1.at<double>(0, 0) > kMaxRectifiedZoom * own) UnzoomedProjection(K1, K2, size, r);
  return r;
}

}  // namespace tubescope
