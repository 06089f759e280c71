#include "analysis/stereo/internal/raw_dic_points.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "analysis/stereo/dic_epipolar.h"
#include "analysis/stereo/internal/dic_grid.h"

namespace tubescope::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Bilinear value of a CV_32F map at (x, y); NaN outside it or next to a NaN.
double Bilinear(const cv::Mat& m, double x, double y) {
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  if (ix < 0 || iy < 0 || ix + 1 >= m.cols || iy + 1 >= m.rows) return kNaN;
  const double tx = x - ix, ty = y - iy;
  const float* a = m.ptr<float>(iy) + ix;
  const float* b = m.ptr<float>(iy + 1) + ix;
  return (1. - ty) * ((1. - tx) * a[0] + tx * a[1]) + ty * ((1. - tx) * b[0] + tx * b[1]);
}

// Where rectified pixel (x, y) of a camera lies in its raw image (its float rectify maps).
Eigen::Vector2d RawOf(const cv::Mat& fx, const cv::Mat& fy, double x, double y) {
  return {Bilinear(fx, x, y), Bilinear(fy, x, y)};
}

// d(raw) / d(rectified) at rectified (x, y), central differences of the maps.
Eigen::Matrix2d RawJacobian(const cv::Mat& fx, const cv::Mat& fy, double x, double y) {
  Eigen::Matrix2d J;
  J.col(0) = 0.5 * (RawOf(fx, fy, x + 1., y) - RawOf(fx, fy, x - 1., y));
  J.col(1) = 0.5 * (RawOf(fx, fy, x, y + 1.) - RawOf(fx, fy, x, y - 1.));
  return J;
}

// The pixel window around `points` (NaN ones skipped) grown by `pad`, inside `image`.
cv::Rect Around(const std::vector<Eigen::Vector2d>& points, int pad, cv::Rect image) {
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) continue;
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  }
  if (x0 > x1) return {};
  return cv::Rect(cv::Point(static_cast<int>(std::floor(x0)) - pad,
                            static_cast<int>(std::floor(y0)) - pad),
                  cv::Point(static_cast<int>(std::ceil(x1)) + 1 + pad,
                            static_cast<int>(std::ceil(y1)) + 1 + pad)) &
         image;
}

// The raw image's window of a rectified window (its border through the maps).
cv::Rect RawWindow(const cv::Mat& fx, const cv::Mat& fy, cv::Rect rectified, cv::Rect image) {
  std::vector<Eigen::Vector2d> border;
  const int xe = rectified.x + rectified.width - 1, ye = rectified.y + rectified.height - 1;
  for (int x = rectified.x; x <= xe; x += 4) {
    border.push_back(RawOf(fx, fy, x, rectified.y)), border.push_back(RawOf(fx, fy, x, ye));
  }
  for (int y = rectified.y; y <= ye; y += 4) {
    border.push_back(RawOf(fx, fy, rectified.x, y)), border.push_back(RawOf(fx, fy, xe, y));
  }
  border.push_back(RawOf(fx, fy, xe, ye));
  return Around(border, 0, image);
}

// Raw pixels -> the rectified image of their camera (undistorted, rotated by R, projected by P).
std::vector<cv::Point2d> Rectified(const std::vector<cv::Point2d>& raw,
                                   const CameraCalibration& cam, const cv::Mat& R,
                                   const cv::Mat& P) {
  std::vector<cv::Point2d> out;
  if (raw.empty()) return out;
  cv::undistortPoints(raw, out, cam.K, cam.dist, R, P,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-7));
  return out;
}

// One grid cell: its left raw pixel, where it lies rectified, and the match's start.
struct Cell {
  int i = 0, j = 0, x = 0, y = 0;
  Eigen::Vector2d rectified_left;
  Eigen::Vector2d start;  // in the right raw image
  EpipolarFrame frame;    // the rectification there
};

// The grid's cells whose subsets lie on one surface of the coarse map, with their starts.
std::vector<Cell> Starts(const RawDicInput& in, cv::Rect raw, int step, int r, double jump_px,
                         cv::Size* grid) {
  grid->width = std::max(0, (raw.width - 2 * r + step - 1) / step);
  grid->height = std::max(0, (raw.height - 2 * r + step - 1) / step);
  std::vector<cv::Point2d> pixels;
  for (int i = 0; i < grid->height; ++i) {
    for (int j = 0; j < grid->width; ++j) {
      pixels.emplace_back(raw.x + r + j * step, raw.y + r + i * step);
    }
  }
  const std::vector<cv::Point2d> rect = Rectified(pixels, in.left, in.pair.R1, in.pair.P1);
  const RectifyMaps& m = in.maps;
  std::vector<Cell> cells;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const double xc = rect[k].x - in.crop.x, yc = rect[k].y - in.crop.y;
    const int ix = static_cast<int>(std::lround(xc)), iy = static_cast<int>(std::lround(yc));
    if (!CoarseSubsetOnOneSurface(in.coarse, ix, iy, r, jump_px)) continue;
    const double d0 = Bilinear(in.coarse, xc, yc);
    if (!(d0 > 0.)) continue;
    Cell c;
    c.i = static_cast<int>(k) / grid->width, c.j = static_cast<int>(k) % grid->width;
    c.x = static_cast<int>(pixels[k].x), c.y = static_cast<int>(pixels[k].y);
    c.rectified_left = {rect[k].x, rect[k].y};
    const double xr = rect[k].x - d0, yr = rect[k].y;
    c.start = RawOf(m.right_fx, m.right_fy, xr, yr);
    c.frame.right = RawJacobian(m.right_fx, m.right_fy, xr, yr);
    c.frame.left = RawJacobian(m.left_fx, m.left_fy, rect[k].x, rect[k].y);
    if (!c.start.allFinite() || !c.frame.right.allFinite() || !c.frame.left.allFinite()) continue;
    cells.push_back(c);
  }
  return cells;
}

// The cells refined row by row, each from its left neighbour's match where that converged,
// else from the one above it (a row's first cell lies at the tube's grazing edge, where the
// coarse start's shape is far off), else from the coarse start. `at`: cell (i, j) -> k.
std::vector<EpipolarMatch> Refine(const EpipolarDicMatcher& dic, const std::vector<Cell>& cells,
                                  cv::Size size, int step, std::vector<int>* at, PairCloud* out) {
  std::vector<EpipolarMatch> matches(cells.size());
  at->assign(static_cast<std::size_t>(size.area()), -1);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const Cell& c = cells[k];
    Eigen::Vector2d start = c.start;
    const EpipolarMatch* shape = nullptr;
    auto predict = [&](int i, int j, const Eigen::Vector2d& offset) {
      if (i < 0 || j < 0) return false;
      const int n = (*at)[static_cast<std::size_t>(i * size.width + j)];
      if (n < 0 || !matches[static_cast<std::size_t>(n)].ok) return false;
      const EpipolarMatch& p = matches[static_cast<std::size_t>(n)];
      const Eigen::Vector2d predicted = p.centre + p.shape * offset;
      if ((predicted - c.start).norm() > 1.) return false;
      start = predicted, shape = &p;
      return true;
    };
    if (!predict(c.i, c.j - 1, {step, 0.})) predict(c.i - 1, c.j, {0., step});
    ++out->refine_attempts;
    matches[k] =
        shape ? dic.Refine(c.x, c.y, start, c.frame, *shape) : dic.Refine(c.x, c.y, start, c.frame);
    out->refine_iterations += static_cast<std::size_t>(matches[k].iterations);
    (*at)[static_cast<std::size_t>(c.i * size.width + c.j)] = static_cast<int>(k);
  }
  return matches;
}

// The matches as a disparity grid (NaN where none) with their sigmas and curvature responses:
// each match's exact rectified column in the right image gives the disparity, its row the
// offset across the epipolar curve (calibration error; dropped beyond max_dy_px).
struct MatchGrid {
  cv::Mat disparity, sigma;  // CV_32F
  CurvatureResponse response;
};

MatchGrid Gridded(const RawDicInput& in, const std::vector<Cell>& cells,
                  const std::vector<EpipolarMatch>& matches, cv::Size size, double max_dy_px) {
  std::vector<cv::Point2d> centres;
  for (const EpipolarMatch& m : matches) centres.emplace_back(m.centre.x(), m.centre.y());
  const std::vector<cv::Point2d> right = Rectified(centres, in.right, in.pair.R2, in.pair.P2);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  MatchGrid g;
  g.disparity = cv::Mat(size, CV_32F, cv::Scalar(nan));
  g.sigma = cv::Mat(size, CV_32F, cv::Scalar(nan));
  for (cv::Mat* m : {&g.response.xx, &g.response.xy, &g.response.yy}) {
    *m = cv::Mat(size, CV_32F, cv::Scalar(0));
  }
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const Cell& c = cells[k];
    const EpipolarMatch& m = matches[k];
    const double dy = right[k].y - c.rectified_left.y();
    if (!m.ok || !std::isfinite(dy) || std::abs(dy) > max_dy_px) continue;
    g.disparity.at<float>(c.i, c.j) = static_cast<float>(c.rectified_left.x() - right[k].x);
    g.sigma.at<float>(c.i, c.j) = static_cast<float>(m.sigma_px);
    g.response.xx.at<float>(c.i, c.j) = static_cast<float>(m.curv_xx);
    g.response.xy.at<float>(c.i, c.j) = static_cast<float>(m.curv_xy);
    g.response.yy.at<float>(c.i, c.j) = static_cast<float>(m.curv_yy);
  }
  return g;
}

// The grid's points less `bias`, triangulated at their rectified left positions, inside the ROI.
void Triangulate(const RawDicInput& in, const std::vector<Cell>& cells, const std::vector<int>& at,
                 const MatchGrid& g, const cv::Mat& bias, const Box& roi, PairCloud* out) {
  const RectifiedToWorld to_world(in.left, in.pair, cv::Point(0, 0));
  const double fb = -in.pair.P2.at<double>(0, 3);
  std::vector<float> depth;
  Eigen::Vector3d p;
  for (int i = 0; i < g.disparity.rows; ++i) {
    for (int j = 0; j < g.disparity.cols; ++j) {
      const float d = g.disparity.at<float>(i, j);
      const int k = at[static_cast<std::size_t>(i * g.disparity.cols + j)];
      if (!std::isfinite(d) || k < 0) continue;
      const Cell& c = cells[static_cast<std::size_t>(k)];
      const double dc = d - bias.at<float>(i, j);
      const Eigen::Vector3d a = to_world.Row(c.rectified_left.y());
      if (!to_world.Point(a, c.rectified_left.x(), dc, &p) || !roi.Contains(p)) continue;
      depth.push_back(static_cast<float>(fb / dc));
      out->points.push_back(p.cast<float>());
      out->intensity.push_back(in.left_raw.at<unsigned char>(c.y, c.x));
      out->sigma_px.push_back(g.sigma.at<float>(i, j));
      out->disparity_px.push_back(static_cast<float>(dc));
    }
  }
  if (!depth.empty()) {
    std::nth_element(depth.begin(), depth.begin() + depth.size() / 2, depth.end());
    out->grid_spacing_mm = in.step_px * depth[depth.size() / 2] / in.left.K.at<double>(0, 0);
  }
}

}  // namespace

void RawDicPoints(const RawDicInput& in, const Box& roi, const StereoOptions& o, PairCloud* out) {
  const int r = o.dic.subset_radius;
  const cv::Rect raw = RawWindow(in.maps.left_fx, in.maps.left_fy, in.box + in.crop.tl(),
                                 cv::Rect(0, 0, in.left_raw.cols, in.left_raw.rows));
  if (raw.width <= 2 * r || raw.height <= 2 * r) return;
  cv::Size size;
  const std::vector<Cell> cells =
      Starts(in, raw, in.step_px, r, o.dic.max_neighbour_jump_px, &size);
  if (cells.empty()) return;
  // The right window: every start, with room for the largest update, shape and spline taps.
  std::vector<Eigen::Vector2d> starts;
  for (const Cell& c : cells) starts.push_back(c.start);
  const int pad = 2 * r + static_cast<int>(std::ceil(2. * o.dic.max_update_px)) + 3;
  const cv::Rect right_window =
      Around(starts, pad, cv::Rect(0, 0, in.right_raw.cols, in.right_raw.rows));
  if (right_window.width <= 2 * r || right_window.height <= 2 * r) return;
  const EpipolarDicMatcher dic(in.left_raw(raw), raw.tl(), in.right_raw(right_window),
                               right_window.tl(), o.dic);
  out->noise_sigma = dic.noise_sigma();
  std::vector<int> at;
  const std::vector<EpipolarMatch> matches = Refine(dic, cells, size, in.step_px, &at, out);
  MatchGrid g = Gridded(in, cells, matches, size, o.max_dy_px);
  out->grid_outliers = RemoveGridOutliers(g.disparity, o.dic_outlier_px);
  const bool correct = o.curvature_correction && o.dic.shape_order == 1;
  const CurvatureResponse* own =
      o.curvature_response == CurvatureModel::kSubset ? &g.response : nullptr;
  const cv::Mat bias = correct ? CurvatureBias(g.disparity, own, in.step_px, r)
                               : cv::Mat(size, CV_32F, cv::Scalar(0));
  Triangulate(in, cells, at, g, bias, roi, out);
}

}  // namespace tubescope::internal
