#include "analysis/stereo/internal/dic_grid.h"

#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <vector>

#include "analysis/stereo/stereo_reconstruction.h"

namespace tubescope::internal {

RectifiedToWorld::RectifiedToWorld(const CameraCalibration& left, const PairCalibration& pair,
                                   cv::Point offset)
    : offset_(offset) {
  const Eigen::Isometry3d T = WorldFromRectified(left, pair);
  const cv::Mat& Q = pair.Q;
  q03_ = Q.at<double>(0, 3), q13_ = Q.at<double>(1, 3), q23_ = Q.at<double>(2, 3);
  q32_ = Q.at<double>(3, 2), q33_ = Q.at<double>(3, 3);
  R_ = T.linear();
  t_ = T.translation();
  ex_ = R_.col(0);
}

namespace {

// The affine shape function fitted to a curved disparity field d(x, y) returns, at the subset
// centre, d + c_xx d_xx + c_xy d_xy + c_yy d_yy: on the tube's convex surface a bias inwards
// that grows with r^2. Each subset's c come from its own gradients (DicMatch::curv_*). The
// curvatures come from second differences of the refined disparities on the grid, averaged over
// a window of ~kCurvatureWindowPx at any grid step (the window's choice: docs/decisions.md).
constexpr double kCurvatureWindowPx = 20.;

// The window's half-width in cells for a grid `step` px apart: (2 cells + 1) step ~ 20 px.
int CurvatureCells(int step) {
  return std::max(1, static_cast<int>(std::lround(0.5 * (kCurvatureWindowPx / step - 1.))));
}

// A cell of the refined disparity grid (CV_32F); outside it: NaN, as a cell not refined.
float GridAt(const cv::Mat& grid, int i, int j) {
  return i < 0 || j < 0 || i >= grid.rows || j >= grid.cols
             ? std::numeric_limits<float>::quiet_NaN()
             : grid.at<float>(i, j);
}

// Per cell of the refined grid its second differences d_xx, d_xy, d_yy (d_xy only `with_xy`)
// and `count` 1 where every one is seen (the surface's curvature, not a sample's); 0 elsewhere.
struct GridCurvatures {
  cv::Mat xx, xy, yy, count;  // CV_32F, the grid's size
};

GridCurvatures SecondDifferences(const cv::Mat& grid, bool with_xy) {
  GridCurvatures g;
  for (cv::Mat* m : {&g.xx, &g.xy, &g.yy, &g.count})
    *m = cv::Mat(grid.size(), CV_32F, cv::Scalar(0));
  auto at = [&](int i, int j) { return GridAt(grid, i, j); };
  for (int i = 0; i < grid.rows; ++i) {
    for (int j = 0; j < grid.cols; ++j) {
      const float m = at(i, j);
      const float dxx = at(i, j - 1) - 2.f * m + at(i, j + 1);
      const float dyy = at(i - 1, j) - 2.f * m + at(i + 1, j);
      const float dxy =
          with_xy
              ? 0.25f * (at(i + 1, j + 1) - at(i + 1, j - 1) - at(i - 1, j + 1) + at(i - 1, j - 1))
              : 0.f;
      if (!std::isfinite(dxx) || !std::isfinite(dyy) || !std::isfinite(dxy)) continue;
      g.xx.at<float>(i, j) = dxx, g.xy.at<float>(i, j) = dxy, g.yy.at<float>(i, j) = dyy;
      g.count.at<float>(i, j) = 1.f;
    }
  }
  return g;
}

// Each cell's sum over the (2 cells + 1)^2 cells around it.
void WindowSum(cv::Mat& m, int cells) {
  const cv::Size window(2 * cells + 1, 2 * cells + 1);
  cv::boxFilter(m, m, -1, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
}

// The bias to subtract per grid cell, px. `c` null: every subset's response the uniform
// r (r + 1) / 6 and d_xy left out (StereoOptions::curvature_response "uniform", the model
// before each subset's own, with the same arithmetic).
}  // namespace

cv::Mat CurvatureBias(const cv::Mat& grid, const CurvatureResponse* c, int step, int radius) {
  GridCurvatures g = SecondDifferences(grid, c != nullptr);
  const int cells = CurvatureCells(step);
  cv::Mat bias(grid.size(), CV_32F, cv::Scalar(0));
  if (!c) {
    cv::Mat sum = g.xx + g.yy;
    WindowSum(sum, cells);
    WindowSum(g.count, cells);
    const double uniform = 0.5 * radius * (radius + 1) / 3. / (static_cast<double>(step) * step);
    for (int i = 0; i < grid.rows; ++i) {
      for (int j = 0; j < grid.cols; ++j) {
        const float n = g.count.at<float>(i, j);
        if (n > 0.f) bias.at<float>(i, j) = static_cast<float>(uniform * sum.at<float>(i, j) / n);
      }
    }
    return bias;
  }
  for (cv::Mat* m : {&g.xx, &g.xy, &g.yy, &g.count}) WindowSum(*m, cells);
  const double per_px2 = 1. / (static_cast<double>(step) * step);  // per grid cell^2 -> per px^2
  for (int i = 0; i < grid.rows; ++i) {
    for (int j = 0; j < grid.cols; ++j) {
      const float n = g.count.at<float>(i, j);
      if (!(n > 0.f) || !std::isfinite(grid.at<float>(i, j))) continue;
      const double response = c->xx.at<float>(i, j) * g.xx.at<float>(i, j) +
                              c->xy.at<float>(i, j) * g.xy.at<float>(i, j) +
                              c->yy.at<float>(i, j) * g.yy.at<float>(i, j);
      bias.at<float>(i, j) = static_cast<float>(per_px2 / n * response);
    }
  }
  return bias;
}

// A refined disparity farther than max_px from what its grid neighbours predict (the median of
// the midpoints of its opposite neighbour pairs: a wrong neighbour spoils one pair only) is a
// wrong match; so is a cell without one pair of opposite neighbours. Returns how many went.
std::size_t RemoveGridOutliers(cv::Mat& grid, double max_px) {
  auto at = [&](int i, int j) { return GridAt(grid, i, j); };
  static constexpr int kPairs[4][2] = {{0, 1}, {1, 0}, {1, 1}, {1, -1}};
  std::vector<cv::Point> bad;
  for (int i = 0; i < grid.rows; ++i) {
    for (int j = 0; j < grid.cols; ++j) {
      const float d = grid.at<float>(i, j);
      if (!std::isfinite(d)) continue;
      float mid[4];
      int n = 0;
      for (const auto& k : kPairs) {  // kept sorted as they come (insertion)
        const float m = 0.5f * (at(i - k[0], j - k[1]) + at(i + k[0], j + k[1]));
        if (!std::isfinite(m)) continue;
        int q = n++;
        for (; q > 0 && mid[q - 1] > m; --q) mid[q] = mid[q - 1];
        mid[q] = m;
      }
      const float median = n == 0 ? 0.f : n % 2 ? mid[n / 2] : 0.5f * (mid[n / 2 - 1] + mid[n / 2]);
      if (n == 0 || std::abs(d - median) > max_px) bad.emplace_back(j, i);
    }
  }
  for (const cv::Point& b : bad) grid.at<float>(b.y, b.x) = std::numeric_limits<float>::quiet_NaN();
  return bad.size();
}

}  // namespace tubescope::internal
