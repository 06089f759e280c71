#include "analysis/stereo/stereo_reconstruction.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>

#include "analysis/stereo/internal/dic_grid.h"
#include "analysis/stereo/internal/raw_dic_points.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

using internal::CurvatureBias;
using internal::CurvatureResponse;
using internal::RectifiedToWorld;
using internal::RemoveGridOutliers;

Eigen::Matrix3d ToEigen3(const cv::Mat& m) {
  Eigen::Matrix3d e;
  cv::cv2eigen(m, e);
  return e;
}

cv::Mat Gray8(const cv::Mat& image) {
  cv::Mat g = image;
  if (g.channels() != 1) cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  if (g.depth() != CV_8U) g.convertTo(g, CV_8U, 1. / 256.);
  return g;
}

cv::Mat Sgbm(const cv::Mat& rl, const cv::Mat& rr, int min_disparity, int num_disparities,
             const StereoOptions& o) {
  const int b = o.block_size;
  auto sgbm = cv::StereoSGBM::create(
      min_disparity, num_disparities, b, 8 * b * b, 32 * b * b, o.lr_max_diff, 0,
      o.uniqueness_ratio, o.speckle_window, o.speckle_range,
      o.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp16;
  sgbm->compute(rl, rr, disp16);
  return disp16;
}

// SGBM's disparities as CV_32F px, NaN where invalid; with coarse_scale 2 matched on the
// images downscaled by two and brought back to their size.
cv::Mat CoarseDisparity(const cv::Mat& rl, const cv::Mat& rr, const PairCloud& range,
                        const StereoOptions& o) {
  const int s = o.coarse_scale;
  cv::Mat l = rl, r = rr;
  if (s > 1) {
    cv::resize(rl, l, cv::Size(), 1. / s, 1. / s, cv::INTER_AREA);
    cv::resize(rr, r, cv::Size(), 1. / s, 1. / s, cv::INTER_AREA);
  }
  const int min_d = static_cast<int>(std::floor(static_cast<double>(range.min_disparity) / s));
  const int num_d = std::max(16, (range.num_disparities / s + 1 + 15) / 16 * 16);
  const cv::Mat disp16 = Sgbm(l, r, min_d, num_d, o);
  cv::Mat d(disp16.size(), CV_32F);
  const short invalid = static_cast<short>((min_d - 1) * 16);
  for (int y = 0; y < d.rows; ++y) {
    const short* src = disp16.ptr<short>(y);
    float* dst = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x) {
      dst[x] = src[x] <= invalid ? std::numeric_limits<float>::quiet_NaN()
                                 : static_cast<float>(s * src[x] / 16.);
    }
  }
  if (s > 1) cv::resize(d, d, rl.size(), 0., 0., cv::INTER_LINEAR);  // NaN spreads: edges drop
  return d;
}

void SgbmPoints(const cv::Mat& rl, const cv::Mat& rr, const RectifiedToWorld& to_world,
                const Box& roi, const StereoOptions& o, PairCloud* out) {
  const cv::Mat disp16 = Sgbm(rl, rr, out->min_disparity, out->num_disparities, o);
  const short invalid = static_cast<short>((out->min_disparity - 1) * 16);
  out->points.reserve(static_cast<std::size_t>(disp16.total() / 2));
  out->intensity.reserve(out->points.capacity());
  Eigen::Vector3d p;
  for (int y = 0; y < disp16.rows; ++y) {
    const short* d = disp16.ptr<short>(y);
    const unsigned char* g = rl.ptr<unsigned char>(y);
    const Eigen::Vector3d a = to_world.Row(y);
    for (int x = 0; x < disp16.cols; ++x) {
      if (d[x] <= invalid || !to_world.Point(a, x, d[x] / 16., &p) || !roi.Contains(p)) continue;
      out->points.push_back(p.cast<float>());
      out->intensity.push_back(g[x]);
    }
  }
}

// The grid step (px of an image of focal length `focal`: the rectified or the raw left one)
// that puts the refined points `spacing_mm` apart on the surface at the median depth of
// SGBM's matches (px per mm = f / z, z = f_rect b / d); at least 2.
int GridStep(const cv::Mat& coarse, const PairCalibration& pair, double spacing_mm, double focal) {
  std::vector<float> d;
  for (int y = 0; y < coarse.rows; y += 8) {
    const float* row = coarse.ptr<float>(y);
    for (int x = 0; x < coarse.cols; x += 8) {
      if (row[x] > 0.f) d.push_back(row[x]);
    }
  }
  if (d.empty()) return 2;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double fb = -pair.P2.at<double>(0, 3);
  return std::max(2, static_cast<int>(std::lround(spacing_mm * focal * d[d.size() / 2] / fb)));
}

// Pass 1 of the rectified DIC matcher: the grid (row i, column j: pixel (r + j step, r + i
// step) of the matcher's left image) refined by IC-GN, each match started from its left
// neighbour's where that one converged; disparities, sigmas and curvature responses, NaN (0)
// where nothing matched.
struct RefinedGrid {
  cv::Mat disparity, sigma;  // CV_32F
  CurvatureResponse response;
};

RefinedGrid RefineGrid(const DicMatcher& dic, const cv::Mat& coarse,
                       const RectifiedToWorld& to_world, const Box& roi, int r, int step,
                       const StereoOptions& o, PairCloud* out) {
  const auto nan = std::numeric_limits<float>::quiet_NaN();
  RefinedGrid g;
  g.disparity = cv::Mat((coarse.rows - 2 * r + step - 1) / step,
                        (coarse.cols - 2 * r + step - 1) / step, CV_32F, cv::Scalar(nan));
  g.sigma = cv::Mat(g.disparity.size(), CV_32F, cv::Scalar(nan));
  for (cv::Mat* m : {&g.response.xx, &g.response.xy, &g.response.yy})
    *m = cv::Mat(g.disparity.size(), CV_32F, cv::Scalar(0));
  Eigen::Vector3d p;
  for (int i = 0; i < g.disparity.rows; ++i) {
    const int y = r + i * step;
    const float* d = coarse.ptr<float>(y);
    const Eigen::Vector3d a = to_world.Row(y);
    DicMatch previous;  // ok false: no neighbour
    for (int j = 0; j < g.disparity.cols; ++j) {
      const int x = r + j * step;
      if (!(d[x] > 0.f) || !to_world.Point(a, x, d[x], &p) || !roi.Contains(p)) {
        previous.ok = false;
        continue;
      }
      ++out->refine_attempts;
      const DicMatch m = dic.RefineFromMap(x, y, coarse, previous, step);
      out->refine_iterations += static_cast<std::size_t>(m.iterations);
      previous = m;
      if (!m.ok || std::abs(m.dy) > o.max_dy_px) continue;
      g.disparity.at<float>(i, j) = static_cast<float>(m.disparity);
      g.sigma.at<float>(i, j) = static_cast<float>(m.sigma_px);
      g.response.xx.at<float>(i, j) = static_cast<float>(m.curv_xx);
      g.response.xy.at<float>(i, j) = static_cast<float>(m.curv_xy);
      g.response.yy.at<float>(i, j) = static_cast<float>(m.curv_yy);
    }
  }
  return g;
}

// Pass 2: wrong matches off (on the grid: the 3D outlier test downstream assumes a dense cloud
// and took the sparse grazing ends of the arcs), the curvature bias off (a second-order subset
// matches the curvature itself: no bias to remove), triangulated into `out` inside the ROI box,
// with the grid's spacing on the surface.
void TriangulateGrid(RefinedGrid& g, const RectifiedToWorld& to_world, const Box& roi,
                     const cv::Mat& rl8, int x0, int r, int step, const PairCalibration& pair,
                     const StereoOptions& o, PairCloud* out) {
  const double fb = -pair.P2.at<double>(0, 3), focal = pair.P1.at<double>(0, 0);
  out->grid_outliers = RemoveGridOutliers(g.disparity, o.dic_outlier_px);
  std::vector<float> depth;
  const bool correct = o.curvature_correction && o.dic.shape_order == 1;
  const CurvatureResponse* own =
      o.curvature_response == CurvatureModel::kSubset ? &g.response : nullptr;
  const cv::Mat bias = correct ? CurvatureBias(g.disparity, own, step, r)
                               : cv::Mat(g.disparity.size(), CV_32F, cv::Scalar(0));
  Eigen::Vector3d p;
  for (int i = 0; i < g.disparity.rows; ++i) {
    const int y = r + i * step;
    const Eigen::Vector3d a = to_world.Row(y);
    for (int j = 0; j < g.disparity.cols; ++j) {
      const float d = g.disparity.at<float>(i, j);
      if (!std::isfinite(d)) continue;
      const int x = r + j * step;
      const double dc = d - bias.at<float>(i, j);
      if (!to_world.Point(a, x, dc, &p) || !roi.Contains(p)) continue;
      depth.push_back(static_cast<float>(fb / dc));
      out->points.push_back(p.cast<float>());
      out->intensity.push_back(rl8.at<unsigned char>(y, x0 + x));
      out->sigma_px.push_back(g.sigma.at<float>(i, j));
      out->disparity_px.push_back(static_cast<float>(dc));
    }
  }
  if (!depth.empty()) {
    std::nth_element(depth.begin(), depth.begin() + depth.size() / 2, depth.end());
    out->grid_spacing_mm = step * depth[depth.size() / 2] / focal;
  }
}

// The DIC matcher: float-map rectification with cubic interpolation, SGBM as the start, IC-GN
// on a grid of left pixels, the shape function's curvature bias removed.
void DicPoints(const cv::Mat& gl, const cv::Mat& gr, const CameraCalibration& left,
               const CameraCalibration& right, const PairCalibration& pair, const RectifyMaps& maps,
               cv::Rect crop, cv::Rect box, const Box& roi, const StereoOptions& o,
               PairCloud* out) {
  cv::Mat rl, rr, rl8, rr8;
  {
    cv::Mat fl, fr;  // the whole images in float, only until they are rectified
    gl.convertTo(fl, CV_32F);
    gr.convertTo(fr, CV_32F);
    cv::remap(fl, rl, maps.left_x(crop), maps.left_y(crop), cv::INTER_CUBIC);
    cv::remap(fr, rr, maps.right_x(crop), maps.right_y(crop), cv::INTER_CUBIC);
  }
  rl.convertTo(rl8, CV_8U);
  rr.convertTo(rr8, CV_8U);
  const cv::Mat coarse_crop = CoarseDisparity(rl8, rr8, *out, o);
  const int r = o.dic.subset_radius;
  // The matcher's images: the left one's columns where the ROI box appears (box: in the crop's
  // coordinates), the right one's where those can match (the disparity range, the largest
  // update and the spline's taps beside).
  const cv::Range lc(std::max(0, box.x - r - 2), std::min(crop.width, box.x + box.width + r + 2));
  const cv::Range rc(std::max(0, lc.start - out->min_disparity - out->num_disparities - 4),
                     std::min(crop.width, lc.end - out->min_disparity + 4));
  if (lc.size() <= 2 * r || rc.size() <= 2 * r) return;
  const cv::Mat coarse = coarse_crop.colRange(lc);
  const double grid_focal = (o.dic_images == DicImages::kRaw ? left.K : pair.P1).at<double>(0, 0);
  const int step =
      o.dic_step_px > 0 ? o.dic_step_px : GridStep(coarse, pair, o.dic_spacing_mm, grid_focal);
  out->grid_step_px = step;
  if (o.dic_images == DicImages::kRaw) {
    const internal::RawDicInput in{gl, gr, left, right, pair, maps, crop, box, coarse_crop, step};
    internal::RawDicPoints(in, roi, o, out);
    return;
  }
  const DicMatcher dic(rl.colRange(lc), rr.colRange(rc), o.dic, rc.start - lc.start);
  rl.release();  // the matcher holds its own copies
  rr.release();
  out->noise_sigma = dic.noise_sigma();
  const RectifiedToWorld to_world(left, pair, crop.tl() + cv::Point(lc.start, 0));
  RefinedGrid grid = RefineGrid(dic, coarse, to_world, roi, r, step, o, out);
  TriangulateGrid(grid, to_world, roi, rl8, lc.start, r, step, pair, o, out);
}

// ReconstructPair with `maps_in` or (null) maps of its own.
PairCloud Reconstruct(const cv::Mat& left_image, const cv::Mat& right_image,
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
  const cv::Mat gl = Gray8(left_image), gr = Gray8(right_image);

  RectifyMaps own;
  if (!maps_in) own = MakeRectifyMaps(left, right, pair, NeedsFloatMaps(o));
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
  if (o.matcher == Matcher::kDic) {
    if (NeedsFloatMaps(o) && maps.left_fx.empty()) {
      throw Error("pair " + pair.id + ": the raw-image DIC matcher needs float rectification maps");
    }
    const cv::Rect box = RoiRectifiedRect(left, pair, roi, o.crop_margin_px);
    DicPoints(gl, gr, left, right, pair, maps, crop, box - crop.tl(), roi, o, &out);
  } else {
    const RectifiedToWorld to_world(left, pair, crop.tl());
    cv::Mat rl, rr;
    cv::remap(gl, rl, maps.left_x(crop), maps.left_y(crop), cv::INTER_LINEAR);
    cv::remap(gr, rr, maps.right_x(crop), maps.right_y(crop), cv::INTER_LINEAR);
    SgbmPoints(rl, rr, to_world, roi, o, &out);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

Eigen::Isometry3d WorldFromRectified(const CameraCalibration& left, const PairCalibration& pair) {
  Eigen::Isometry3d T_left_rect = Eigen::Isometry3d::Identity();
  T_left_rect.linear() = ToEigen3(pair.R1).transpose();
  return left.T_world_cam * T_left_rect;
}

void StereoOptions::Check() const {
  options::Expect(block_size >= 1 && block_size <= 11 && block_size % 2 == 1, "block_size",
                  block_size, "an odd number from 1 to 11");
  options::ExpectInRange("uniqueness_ratio", uniqueness_ratio, 0, 100);
  options::ExpectNonNegative("speckle_window", speckle_window);
  options::ExpectInRange("speckle_range", speckle_range, 0, 1000);
  options::ExpectInRange("lr_max_diff", lr_max_diff, -1, 1000);
  options::ExpectNonNegative("disparity_margin_px", disparity_margin_px);
  options::ExpectNonNegative("crop_margin_px", crop_margin_px);
  options::ExpectInRange("dic_step_px", dic_step_px, 0, 64);
  options::ExpectPositive("dic_spacing_mm", dic_spacing_mm);
  options::ExpectInRange("coarse_scale", coarse_scale, 1, 2);
  options::ExpectPositive("max_dy_px", max_dy_px);
  options::ExpectPositive("dic_outlier_px", dic_outlier_px);

  dic.Check();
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

bool NeedsFloatMaps(const StereoOptions& o) {
  return o.matcher == Matcher::kDic && o.dic_images == DicImages::kRaw;
}

RectifyMaps MakeRectifyMaps(const CameraCalibration& left, const CameraCalibration& right,
                            const PairCalibration& pair, bool float_maps) {
  if (pair.R1.empty()) throw Error("pair " + pair.id + ": calibration has no rectification");
  RectifyMaps m;
  cv::initUndistortRectifyMap(left.K, left.dist, pair.R1, pair.P1, left.image_size, CV_16SC2,
                              m.left_x, m.left_y);
  cv::initUndistortRectifyMap(right.K, right.dist, pair.R2, pair.P2, right.image_size, CV_16SC2,
                              m.right_x, m.right_y);
  if (!float_maps) return m;
  cv::initUndistortRectifyMap(left.K, left.dist, pair.R1, pair.P1, left.image_size, CV_32FC1,
                              m.left_fx, m.left_fy);
  cv::initUndistortRectifyMap(right.K, right.dist, pair.R2, pair.P2, right.image_size, CV_32FC1,
                              m.right_fx, m.right_fy);
  return m;
}

PairCloud ReconstructPair(const cv::Mat& left_image, const cv::Mat& right_image,
                          const CameraCalibration& left, const CameraCalibration& right,
                          const PairCalibration& pair, const Box& roi, const StereoOptions& o) {
  return Reconstruct(left_image, right_image, left, right, pair, roi, o, nullptr);
}

PairCloud ReconstructPair(const cv::Mat& left_image, const cv::Mat& right_image,
                          const CameraCalibration& left, const CameraCalibration& right,
                          const PairCalibration& pair, const Box& roi, const StereoOptions& o,
                          const RectifyMaps& maps) {
  return Reconstruct(left_image, right_image, left, right, pair, roi, o, &maps);
}

}  // namespace tubescope
