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

PairCloud ReconstructPair(const cv::Mat& left_image, const cv::Mat& right_image,
                          const CameraCalibration& left, const CameraCalibration& right,
                          const PairCalibration& pair, const Box& roi, const StereoOptions& o) {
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

  cv::Mat m1x, m1y, m2x, m2y, rl, rr;
  cv::initUndistortRectifyMap(left.K, left.dist, pair.R1, pair.P1, left.image_size, CV_16SC2, m1x,
                              m1y);
  cv::initUndistortRectifyMap(right.K, right.dist, pair.R2, pair.P2, right.image_size, CV_16SC2,
                              m2x, m2y);
  cv::remap(gl, rl, m1x, m1y, cv::INTER_LINEAR);
  cv::remap(gr, rr, m2x, m2y, cv::INTER_LINEAR);

  PairCloud out;
  out.pair = pair.id;
  RoiDisparityRange(left, pair, roi, o.disparity_margin_px, &out.min_disparity,
                    &out.num_disparities);
  const int b = o.block_size;
  auto sgbm = cv::StereoSGBM::create(
      out.min_disparity, out.num_disparities, b, 8 * b * b, 32 * b * b, o.lr_max_diff, 0,
      o.uniqueness_ratio, o.speckle_window, o.speckle_range,
      o.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp16;
  sgbm->compute(rl, rr, disp16);

  const Eigen::Isometry3d T_world_rect = WorldFromRectified(left, pair);
  const cv::Mat& Q = pair.Q;
  const double q03 = Q.at<double>(0, 3), q13 = Q.at<double>(1, 3), q23 = Q.at<double>(2, 3),
               q32 = Q.at<double>(3, 2), q33 = Q.at<double>(3, 3);
  const short invalid = static_cast<short>((out.min_disparity - 1) * 16);
  for (int y = 0; y < disp16.rows; ++y) {
    const short* d = disp16.ptr<short>(y);
    const unsigned char* g = rl.ptr<unsigned char>(y);
    for (int x = 0; x < disp16.cols; ++x) {
      if (d[x] <= invalid) continue;
      const double disp = d[x] / 16.;
      const double w = q32 * disp + q33;
      if (std::abs(w) < 1e-12) continue;
      const Eigen::Vector3d p_rect((x + q03) / w, (y + q13) / w, q23 / w);
      const Eigen::Vector3d p = T_world_rect * p_rect;
      if (!roi.Contains(p)) continue;
      out.points.push_back(p.cast<float>());
      out.intensity.push_back(g[x]);
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace tubescope
