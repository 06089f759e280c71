#include "analysis/stereo_reconstruction.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>

#include "core/error.h"

namespace tubescope {
namespace {

Eigen::Matrix3d ToEigen3(const cv::Mat& m) {
  Eigen::Matrix3d e;
  cv::cv2eigen(m, e);
  return e;
}

// Rectified left camera frame -> world.
Eigen::Isometry3d WorldFromRectified(const CameraCalibration& left, const PairCalibration& pair) {
  Eigen::Isometry3d T_left_rect = Eigen::Isometry3d::Identity();
  T_left_rect.linear() = ToEigen3(pair.R1).transpose();
  return left.T_world_cam * T_left_rect;
}

}  // namespace

void StereoOptions::Check() const {
  options::Expect(block_size >= 1 && block_size <= 11 && block_size % 2 == 1, "block_size",
                  block_size, "an odd number from 1 to 11");
  options::ExpectInRange("uniqueness_ratio", uniqueness_ratio, 0, 100);
  options::ExpectNonNegative("speckle_window", speckle_window);
  options::ExpectInRange("speckle_range", speckle_range, 0, 1000);
  options::ExpectInRange("lr_max_diff", lr_max_diff, -1, 1000);
  options::ExpectNonNegative("disparity_margin_px", disparity_margin_px);
  options::ExpectNonNegative("crop_margin_px", crop_margin_px);
}

cv::Rect RoiRectifiedRect(const CameraCalibration& left, const PairCalibration& pair,
                          const Box& roi, int margin_px) {
  const Eigen::Isometry3d T_rect_world = WorldFromRectified(left, pair).inverse();
  const cv::Mat& P = pair.P1;
  double u0 = 1e30, u1 = -1e30, v0 = 1e30, v1 = -1e30;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? roi.max.x() : roi.min.x(),
                                 (k & 2) ? roi.max.y() : roi.min.y(),
                                 (k & 4) ? roi.max.z() : roi.min.z());
    const Eigen::Vector3d q = T_rect_world * corner;
    if (q.z() <= 1.) return cv::Rect(0, 0, left.image_size.width, left.image_size.height);
    const double u = (P.at<double>(0, 0) * q.x() + P.at<double>(0, 2) * q.z()) / q.z();
    const double v = (P.at<double>(1, 1) * q.y() + P.at<double>(1, 2) * q.z()) / q.z();
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const cv::Rect r(static_cast<int>(std::floor(u0)) - margin_px,
                   static_cast<int>(std::floor(v0)) - margin_px,
                   static_cast<int>(std::ceil(u1 - u0)) + 2 * margin_px + 1,
                   static_cast<int>(std::ceil(v1 - v0)) + 2 * margin_px + 1);
  return r & cv::Rect(0, 0, left.image_size.width, left.image_size.height);
}

void RoiDisparityRange(const CameraCalibration& left, const PairCalibration& pair, const Box& roi,
                       double margin_px, int* min_disparity, int* num_disparities) {
  const Eigen::Isometry3d T_rect_world = WorldFromRectified(left, pair).inverse();
  // With CALIB_ZERO_DISPARITY, disparity = -P2(0,3) / z in the rectified frame.
  const double fb = -pair.P2.at<double>(0, 3);
  double dmin = 1e30, dmax = -1e30;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? roi.max.x() : roi.min.x(),
                                 (k & 2) ? roi.max.y() : roi.min.y(),
                                 (k & 4) ? roi.max.z() : roi.min.z());
    const double z = (T_rect_world * corner).z();
    if (z <= 1.) continue;
    dmin = std::min(dmin, fb / z);
    dmax = std::max(dmax, fb / z);
  }
  if (dmin > dmax) throw Error("pair " + pair.id + ": the ROI box is behind the cameras");
  *min_disparity = static_cast<int>(std::floor(dmin - margin_px));
  const int span = static_cast<int>(std::ceil(dmax + margin_px)) - *min_disparity;
  *num_disparities = std::max(16, (span + 15) / 16 * 16);
}

RectifyMaps MakeRectifyMaps(const CameraCalibration& left, const CameraCalibration& right,
                            const PairCalibration& pair) {
  if (pair.R1.empty()) throw Error("pair " + pair.id + ": calibration has no rectification");
  RectifyMaps m;
  cv::initUndistortRectifyMap(left.K, left.dist, pair.R1, pair.P1, left.image_size, CV_16SC2,
                              m.left_x, m.left_y);
  cv::initUndistortRectifyMap(right.K, right.dist, pair.R2, pair.P2, right.image_size, CV_16SC2,
                              m.right_x, m.right_y);
  return m;
}

PairCloud ReconstructPair(const cv::Mat& left_image, const cv::Mat& right_image,
                          const CameraCalibration& left, const CameraCalibration& right,
                          const PairCalibration& pair, const Box& roi, const StereoOptions& o,
                          const RectifyMaps* maps_in) {
  const auto start = std::chrono::steady_clock::now();
  if (left_image.size() != left.image_size || right_image.size() != right.image_size) {
    throw Error("pair " + pair.id + ": image size differs from the calibration (" +
                std::to_string(left.image_size.width) + "x" +
                std::to_string(left.image_size.height) + " expected)");
  }
  if (pair.R1.empty()) throw Error("pair " + pair.id + ": calibration has no rectification");
  cv::Mat gl = left_image, gr = right_image;
  if (gl.channels() != 1) cv::cvtColor(left_image, gl, cv::COLOR_BGR2GRAY);
  if (gr.channels() != 1) cv::cvtColor(right_image, gr, cv::COLOR_BGR2GRAY);
  if (gl.depth() != CV_8U) gl.convertTo(gl, CV_8U, 1. / 256.);
  if (gr.depth() != CV_8U) gr.convertTo(gr, CV_8U, 1. / 256.);

  RectifyMaps own;
  if (!maps_in) own = MakeRectifyMaps(left, right, pair);
  const RectifyMaps& maps = maps_in ? *maps_in : own;
  PairCloud out;
  out.pair = pair.id;
  RoiDisparityRange(left, pair, roi, o.disparity_margin_px, &out.min_disparity,
                    &out.num_disparities);
  // Only the rectified rows and columns where the ROI box can appear are matched; the crop
  // starts (min + num) disparities left of the box so SGBM's invalid left band falls outside.
  cv::Rect crop(0, 0, left.image_size.width, left.image_size.height);
  if (o.crop_to_roi) {
    const cv::Rect box = RoiRectifiedRect(left, pair, roi, o.crop_margin_px);
    const int x0 = std::max(0, box.x - out.min_disparity - out.num_disparities);
    crop = cv::Rect(x0, box.y, box.x + box.width - x0, box.height) &
           cv::Rect(0, 0, left.image_size.width, left.image_size.height);
    if (crop.empty()) throw Error("pair " + pair.id + ": the ROI box is outside the images");
  }
  cv::Mat rl, rr;
  cv::remap(gl, rl, maps.left_x(crop), maps.left_y(crop), cv::INTER_LINEAR);
  cv::remap(gr, rr, maps.right_x(crop), maps.right_y(crop), cv::INTER_LINEAR);
  const int b = o.block_size;
  auto sgbm = cv::StereoSGBM::create(
      out.min_disparity, out.num_disparities, b, 8 * b * b, 32 * b * b, o.lr_max_diff, 0,
      o.uniqueness_ratio, o.speckle_window, o.speckle_range,
      o.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp16;
  sgbm->compute(rl, rr, disp16);

  // Reprojection (Q) and the move to the world frame folded per row: with w = q32 d + q33,
  // p = (a_row + ex x) / w + t, where a_row = R (crop.x + q03, y + crop.y + q13, q23), ex = R e_x.
  const Eigen::Isometry3d T_world_rect = WorldFromRectified(left, pair);
  const cv::Mat& Q = pair.Q;
  const double q03 = Q.at<double>(0, 3), q13 = Q.at<double>(1, 3), q23 = Q.at<double>(2, 3),
               q32 = Q.at<double>(3, 2), q33 = Q.at<double>(3, 3);
  const Eigen::Matrix3d R = T_world_rect.linear();
  const Eigen::Vector3d t = T_world_rect.translation(), ex = R.col(0);
  const short invalid = static_cast<short>((out.min_disparity - 1) * 16);
  out.points.reserve(static_cast<std::size_t>(disp16.total() / 2));
  out.intensity.reserve(out.points.capacity());
  for (int y = 0; y < disp16.rows; ++y) {
    const short* d = disp16.ptr<short>(y);
    const unsigned char* g = rl.ptr<unsigned char>(y);
    const Eigen::Vector3d a = R * Eigen::Vector3d(crop.x + q03, y + crop.y + q13, q23);
    for (int x = 0; x < disp16.cols; ++x) {
      if (d[x] <= invalid) continue;
      const double w = q32 * (d[x] / 16.) + q33;
      if (std::abs(w) < 1e-12) continue;
      const Eigen::Vector3d p = (a + ex * x) / w + t;
      if (!roi.Contains(p)) continue;
      out.points.push_back(p.cast<float>());
      out.intensity.push_back(g[x]);
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace tubescope
