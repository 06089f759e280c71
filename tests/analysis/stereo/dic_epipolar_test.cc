// The raw-image DIC matcher (the epipolar variant): two unrectified cameras whose
// rectifications are known (a rotation and scale each, as the rectify maps give them locally),
// a slanted patch between them (a disparity ramp along the rectified rows) with a sub-pixel
// disparity: the epipolar IC-GN recovers the disparity from an integer start, its sigma is
// honest; then the same with a disparity curved along the rows (a convex surface's): its
// curvature response predicts the affine subset's bias.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "analysis/stereo/dic_epipolar.h"
#include "analysis/stereo/stereo_reconstruction.h"

namespace tubescope {
namespace {

// Gaussian dots (radius ~2.5 px) at random places of a pattern plane, rendered through any map
// from image pixel to pattern point, with noise, as 8-bit.
class Speckle2D {
 public:
  Speckle2D(int cols, int rows, unsigned seed) : cols_(cols + 40) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-20., cols + 20.), uy(-20., rows + 20.), ua(20., 50.);
    buckets_.resize(static_cast<std::size_t>((cols + 40) / kCell + 1) * ((rows + 40) / kCell + 1));
    for (int i = 0; i < (cols + 40) * (rows + 40) / 20; ++i) {
      const cv::Point3d d(ux(rng), uy(rng), ua(rng));
      buckets_[Bucket(d.x, d.y)].push_back(d);
    }
  }
  cv::Mat Render(int cols, int rows, const std::function<Eigen::Vector2d(double, double)>& pattern,
                 double noise, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0., noise);
    cv::Mat out(rows, cols, CV_8U);
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        const Eigen::Vector2d p = pattern(x, y);
        double v = 40.;
        for (int by = -1; by <= 1; ++by) {
          for (int bx = -1; bx <= 1; ++bx) {
            const std::size_t b = Bucket(p.x() + bx * kCell, p.y() + by * kCell);
            if (b >= buckets_.size()) continue;
            for (const cv::Point3d& d : buckets_[b]) {
              const double r2 = (p.x() - d.x) * (p.x() - d.x) + (p.y() - d.y) * (p.y() - d.y);
              v += d.z * std::exp(-r2 / (2. * 2.5 * 2.5));
            }
          }
        }
        out.at<unsigned char>(y, x) = cv::saturate_cast<unsigned char>(v + n(rng));
      }
    }
    return out;
  }

 private:
  static constexpr int kCell = 10;  // > 4 dot radii: the 3 x 3 buckets around hold every dot seen
  std::size_t Bucket(double x, double y) const {
    const int bx = static_cast<int>(std::floor((x + 20.) / kCell));
    const int by = static_cast<int>(std::floor((y + 20.) / kCell));
    if (bx < 0 || by < 0) return static_cast<std::size_t>(-1);
    return static_cast<std::size_t>(by) * (cols_ / kCell + 1) + bx;
  }
  int cols_;
  std::vector<std::vector<cv::Point3d>> buckets_;
};

struct WarpStats {
  int n = 0, tried = 0;
  double mean = 0., rms = 0., sigma = 0., response = 0.;
};

Eigen::Matrix2d RotationScale(double angle, double scale) {
  Eigen::Matrix2d m;
  m << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return scale * m;
}

// Left raw pixel p: rectified q = L^-1 p; the right camera sees it at rectified
// (q.x - d(q), q.y), raw R (that). d = 6.4 + 0.03 (q.x - xc) + k (q.x - xc)^2 / 2.
WarpStats MatchWarp(double k) {
  const int cols = 300, rows = 240;
  const Eigen::Matrix2d L = RotationScale(0.06, 0.9), R = RotationScale(-0.05, 0.88);
  const Eigen::Matrix2d Li = L.inverse(), Ri = R.inverse();
  const double xc = 150.;
  auto disparity = [&](double qx) {
    return 6.4 + 0.03 * (qx - xc) + 0.5 * k * (qx - xc) * (qx - xc);
  };
  auto right_of = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = Li * p;
    return Eigen::Vector2d(R * Eigen::Vector2d(q.x() - disparity(q.x()), q.y()));
  };
  const Speckle2D speckle(cols, rows, 21);
  const cv::Mat left = speckle.Render(
      cols, rows, [](double x, double y) { return Eigen::Vector2d(x, y); }, 1.0, 1);
  const cv::Mat right = speckle.Render(
      cols, rows,
      [&](double X, double Y) {
        // The left pixel the right pixel shows: rectified row q.y = (Ri X).y, column by fixed
        // point.
        const Eigen::Vector2d s = Ri * Eigen::Vector2d(X, Y);
        double qx = s.x() + 6.4;
        for (int i = 0; i < 30; ++i) qx = s.x() + disparity(qx);
        return Eigen::Vector2d(L * Eigen::Vector2d(qx, s.y()));
      },
      1.0, 2);
  const EpipolarDicMatcher dic(left, {0, 0}, right, {0, 0}, StereoOptions{}.dic);
  const EpipolarFrame frame{L, R};
  WarpStats s;
  for (int y = 20; y < rows - 20; y += 3) {
    for (int x = 20; x < cols - 20; x += 3) {
      const Eigen::Vector2d truth = right_of({x, y});
      if (truth.x() < 12 || truth.y() < 12 || truth.x() > cols - 12 || truth.y() > rows - 12)
        continue;
      ++s.tried;
      const Eigen::Vector2d start(std::round(truth.x()), std::round(truth.y()));  // integer
      const EpipolarMatch m = dic.Refine(x, y, start, frame);
      if (!m.ok) continue;
      // The disparity's error: the match's rectified column against the truth's.
      const double e = -((Ri * m.centre).x() - (Ri * truth).x());
      s.mean += e;
      s.rms += e * e;
      s.sigma += m.sigma_px;
      s.response += m.curv_xx;
      ++s.n;
    }
  }
  s.mean /= s.n, s.rms = std::sqrt(s.rms / s.n), s.sigma /= s.n, s.response /= s.n;
  std::printf(
      "raw-image DIC, k = %g: %d of %d points, disparity error mean %+.4f px, RMS %.4f "
      "px, sigma %.4f px, mean curv_xx %.2f\n",
      k, s.n, s.tried, s.mean, s.rms, s.sigma, s.response);
  return s;
}

TEST(EpipolarDic, RecoversASubPixelDisparityBetweenUnrectifiedImagesWithAnHonestSigma) {
  const WarpStats s = MatchWarp(0.);
  EXPECT_GT(s.n, 0.99 * s.tried);
  EXPECT_LT(std::abs(s.mean), 0.005);
  EXPECT_LT(s.rms, 0.03);
  EXPECT_GT(s.rms / s.sigma, 0.5);
  EXPECT_LT(s.rms / s.sigma, 2.0);
}

// Measured when written (r = 5, tolerance 0.01 px as the stereo stage): flat 5526 of 5531 points,
// mean -0.0002 px, RMS 0.0256, sigma 0.0204; curved (k = 2e-3) 5407 of 5510, mean +0.0114 px
// against the response's +0.0118.
// The disparity errs by curv_xx d_xx (d_xx per left raw px^2 = k / 0.9^2 here, the grid's
// units), the affine subset's bias that the stereo grid's curvature correction removes.
TEST(EpipolarDic, CurvatureResponsePredictsTheAffineSubsetsBias) {
  const double k = 2e-3, d_xx = k / (0.9 * 0.9);
  const WarpStats s = MatchWarp(k);
  const int r = 5;
  EXPECT_GT(s.n, 0.97 * s.tried);  // 98 %: the affine subset cannot follow the curve exactly
  // Evenly textured: near the rectified matcher's uniform r (r + 1) / 6.
  EXPECT_GT(s.response, 0.5 * r * (r + 1) / 6.);
  EXPECT_LT(s.response, 2.0 * r * (r + 1) / 6.);
  EXPECT_NEAR(s.mean, s.response * d_xx, 0.15 * s.response * d_xx);
}

}  // namespace
}  // namespace tubescope
