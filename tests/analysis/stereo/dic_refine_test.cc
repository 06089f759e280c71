// DIC refinement of stereo correspondences: the cubic B-spline image and
// IC-GN on a speckle pair with a known sub-pixel disparity ramp (accuracy, no pixel locking, a
// sigma that matches the error), and Middlebury's real pairs against their ground truth (SGBM's
// disparities refined where the subset lies on one surface).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <utility>
#include <vector>

#include "analysis/stereo/bspline_image.h"
#include "analysis/stereo/dic_refine.h"

namespace tubescope {
namespace {

TEST(BsplineImage, InterpolatesPixelsExactlyAndSmoothFunctionsClosely) {
  cv::Mat img(60, 80, CV_64F);
  auto fn = [](double x, double y) { return 100. + 50. * std::sin(0.3 * x) * std::cos(0.2 * y); };
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) img.at<double>(y, x) = fn(x, y);
  }
  const BsplineImage s(img);
  double worst_node = 0., worst = 0., worst_gx = 0.;
  for (int y = 5; y < 55; ++y) {
    for (int x = 5; x < 75; ++x) {
      worst_node = std::max(worst_node, std::abs(s.Value(x, y) - img.at<double>(y, x)));
      const double fx = x + 0.37, fy = y + 0.61;
      double gx = 0., gy = 0.;
      const double v = s.ValueGradient(fx, fy, &gx, &gy);
      worst = std::max(worst, std::abs(v - fn(fx, fy)));
      const double want_gx = 50. * 0.3 * std::cos(0.3 * fx) * std::cos(0.2 * fy);
      worst_gx = std::max(worst_gx, std::abs(gx - want_gx));
    }
  }
  // An interpolating spline, to the float rounding of its coefficients (a few 1e-6 of these
  // 150 grey levels; the images' own noise is about 1).
  EXPECT_LT(worst_node, 1e-4);
  EXPECT_LT(worst, 0.05);    // of 50 grey levels amplitude
  EXPECT_LT(worst_gx, 0.1);  // of 15 / px
}

// The whole-image gradients (the DIC reference subset's, from 1D prefilters) equal the 2D
// spline's ValueGradient at every pixel centre, borders (mirrored) and the column strips'
// seams included (to the float rounding of the spline's coefficients); in float they are those
// values rounded.
TEST(BsplineImage, PixelGradientsEqualTheSplinesGradientAtPixelCentres) {
  cv::Mat img(37, 153, CV_8U);
  cv::randu(img, 0, 256);
  const BsplineImage s(img);
  cv::Mat gx, gy;
  SplinePixelGradients(img, &gx, &gy);
  ASSERT_EQ(gx.size(), img.size());
  double worst = 0.;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      double ex = 0., ey = 0.;
      s.ValueGradient(x, y, &ex, &ey);
      worst =
          std::max({worst, std::abs(gx.at<double>(y, x) - ex), std::abs(gy.at<double>(y, x) - ey)});
    }
  }
  EXPECT_LT(worst, 1e-4);  // grey levels / px, of gradients up to 255
  cv::Mat fx, fy;
  SplinePixelGradients(img, &fx, &fy, CV_32F);
  ASSERT_EQ(fx.type(), CV_32F);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      ASSERT_EQ(fx.at<float>(y, x), static_cast<float>(gx.at<double>(y, x)));
      ASSERT_EQ(fy.at<float>(y, x), static_cast<float>(gy.at<double>(y, x)));
    }
  }
}

// A row of the spline (vertical interpolation only, then the 1D spline along it) is the 2D
// spline, at any height and column, borders (mirrored) included.
TEST(BsplineImage, SampleRowThenInterpolate1DEqualsValue) {
  cv::Mat img(37, 53, CV_8U);
  cv::randu(img, 0, 256);
  const BsplineImage s(img);
  std::vector<double> row(64);
  double worst = 0.;
  for (double y : {-0.7, 0., 3.25, 18.5, 35.9, 36.4}) {
    const int x0 = -4;
    s.SampleRow(y, x0, static_cast<int>(row.size()), row.data());
    for (double x = -2.; x < 54.; x += 0.37) {
      const int ix = static_cast<int>(std::floor(x));
      worst = std::max(worst, std::abs(Interpolate1D(&row[ix - 1 - x0], x - ix) - s.Value(x, y)));
    }
  }
  EXPECT_LT(worst, 1e-9);
}

// An affine subset's samples (the raw-image matcher's) are the 2D spline's values at the warped
// points, inside the image and across its (mirrored) border.
TEST(BsplineImage, SampleAffineEqualsValueAtTheWarpedPoints) {
  cv::Mat img(37, 53, CV_8U);
  cv::randu(img, 0, 256);
  const BsplineImage s(img);
  const int r = 4, n = (2 * r + 1) * (2 * r + 1);
  const double A[4] = {0.93, -0.12, 0.08, 1.05};
  std::vector<double> out(n);
  double worst = 0.;
  for (const auto& [x, y] : {std::pair{20.3, 17.8}, std::pair{2.5, 3.1}, std::pair{50.2, 35.6}}) {
    s.SampleAffine(x, y, A, r, out.data());
    for (int dy = -r, k = 0; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++k) {
        const double want = s.Value(x + A[0] * dx + A[1] * dy, y + A[2] * dx + A[3] * dy);
        worst = std::max(worst, std::abs(out[k] - want));
      }
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(BsplineImage, NoiseEstimateOfAFlatNoisyImage) {
  cv::Mat img(200, 200, CV_64F);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0., 2.);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) img.at<double>(y, x) = 100. + 0.2 * x + noise(rng);
  }
  EXPECT_NEAR(EstimateNoiseSigma(img), 2., 0.15);
}

// An 8-bit image's estimate (summed in integers) is the float filter's.
TEST(BsplineImage, NoiseEstimateOfAnEightBitImageIsTheFloatFiltersToRounding) {
  cv::Mat img(1201, 1603, CV_8UC1);
  cv::randu(img, 0, 256);
  cv::Mat f;
  img.convertTo(f, CV_32F);
  const double fast = EstimateNoiseSigma(img), generic = EstimateNoiseSigma(f);
  std::printf("8-bit %.17g, float %.17g\n", fast, generic);
  EXPECT_NEAR(fast, generic, 1e-9 * generic);
}

// A continuous speckle pattern: Gaussian dots of radius ~2.5 px at random places.
struct Speckle {
  std::vector<cv::Point3d> dots;  // x, y, amplitude
  double radius = 2.5;
  Speckle(int cols, int rows, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-5., cols + 5.), uy(-5., rows + 5.), ua(20., 50.);
    const int n = cols * rows / 20;  // mean ~110 grey levels, peaks below 255
    for (int i = 0; i < n; ++i) dots.push_back({ux(rng), uy(rng), ua(rng)});
  }
  // Rendered with a per-pixel x mapping (x_pixel -> pattern x) and noise, as 8-bit.
  cv::Mat Render(int cols, int rows, const std::function<double(double)>& map_x, double noise,
                 unsigned seed) const {
    cv::Mat acc(rows, cols, CV_64F, cv::Scalar(40.));
    const double s2 = 2. * radius * radius;
    for (const cv::Point3d& d : dots) {
      for (int y = std::max(0, int(d.y - 4 * radius));
           y < std::min(rows, int(d.y + 4 * radius) + 1); ++y) {
        for (int x = 0; x < cols; ++x) {
          const double px = map_x(x);
          if (std::abs(px - d.x) > 4 * radius) continue;
          acc.at<double>(y, x) +=
              d.z * std::exp(-((px - d.x) * (px - d.x) + (y - d.y) * (y - d.y)) / s2);
        }
      }
    }
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0., noise);
    for (double& v : cv::Mat_<double>(acc)) v += n(rng);
    cv::Mat out;
    acc.convertTo(out, CV_8U);  // rounds and saturates like a camera
    return out;
  }
};

TEST(DicRefine, RecoversASubPixelDisparityRampWithoutPixelLocking) {
  const int cols = 420, rows = 300;
  // Disparity ramp over the points' columns x0..x1: d = 6 + (x - x0) / (x1 - x0), so every
  // fractional part occurs equally often.
  const int x0 = 20, x1 = cols - 20;
  const double span = x1 - x0;
  const auto disparity = [&](double xl) { return 6. + (xl - x0) / span; };
  const Speckle speckle(cols, rows, 11);
  const cv::Mat left = speckle.Render(
      cols, rows, [](double x) { return x; }, 1.0, 1);
  // x_right = x_left - d(x_left)  =>  x_left = (x_right + 6 - x0 / span) / (1 - 1 / span).
  const cv::Mat right = speckle.Render(
      cols, rows, [&](double xr) { return (xr + 6. - x0 / span) / (1. - 1. / span); }, 1.0, 2);
  const DicMatcher dic(left, right);
  EXPECT_NEAR(dic.noise_sigma(), 1.0, 0.35);

  std::vector<double> err, sigma;
  int histogram[16] = {0};
  for (int y = 12; y < rows - 12; y += 3) {
    for (int x = x0; x < x1; x += 3) {
      const double truth = disparity(x);
      const DicMatch m = dic.Refine(x, y, std::round(truth));  // an integer start
      ASSERT_TRUE(m.ok) << x << "," << y << " zncc " << m.zncc << " iterations " << m.iterations
                        << " error " << m.disparity - truth;
      err.push_back(m.disparity - truth);
      sigma.push_back(m.sigma_px);
      ++histogram[static_cast<int>((m.disparity - std::floor(m.disparity)) * 16.) % 16];
      EXPECT_LT(std::abs(m.dy), 0.05);
    }
  }
  double mean = 0., rms = 0., mean_sigma = 0.;
  for (std::size_t i = 0; i < err.size(); ++i) {
    mean += err[i];
    rms += err[i] * err[i];
    mean_sigma += sigma[i];
  }
  mean /= err.size();
  rms = std::sqrt(rms / err.size());
  mean_sigma /= sigma.size();
  std::printf(
      "DIC on the speckle ramp: %zu points, mean error %+.4f px, RMS %.4f px, "
      "predicted sigma %.4f px\n",
      err.size(), mean, rms, mean_sigma);
  EXPECT_LT(std::abs(mean), 0.005);
  EXPECT_LT(rms, 0.02);
  // The matching sigma is an honest prediction of the error, not merely large.
  EXPECT_GT(rms / mean_sigma, 0.5);
  EXPECT_LT(rms / mean_sigma, 2.0);
  // No pixel locking: every 1/16-px bin of the fractional parts within 20 % of the mean.
  const double per_bin = err.size() / 16.;
  for (int b = 0; b < 16; ++b) {
    EXPECT_NEAR(histogram[b], per_bin, 0.2 * per_bin) << "bin " << b;
  }
}

// A curved disparity field d = 6 + k (x - xc)^2 / 2 (a convex surface's, exaggerated): the
// affine subset returns d + k / 2 r (r + 1) / 3 at its centre (the bias that stereo's
// curvature_correction removes from the grid), the second-order one d itself, with an honest,
// larger sigma. Measured when written (r = 10, k = 1e-3, 6322 points): order 1 mean error
// +0.0178 px (predicted +0.0183), RMS 0.0201 px, sigma 0.0085 px; order 2 mean -0.0002 px, RMS
// 0.0163 px, sigma 0.0160 px.
TEST(DicRefine, SecondOrderShapeFunctionMatchesACurvedDisparityWithoutBias) {
  const int cols = 420, rows = 200;
  const double k = 1e-3, xc = 0.5 * cols;
  const auto disparity = [&](double xl) { return 6. + 0.5 * k * (xl - xc) * (xl - xc); };
  const Speckle speckle(cols, rows, 12);
  const cv::Mat left = speckle.Render(
      cols, rows, [](double x) { return x; }, 1.0, 3);
  // x_right = x_left - d(x_left): with u = x_left - xc, u - k u^2 / 2 = x_right - xc + 6.
  const cv::Mat right = speckle.Render(
      cols, rows,
      [&](double xr) {
        const double w = xr - xc + 6.;
        return xc + (1. - std::sqrt(std::max(0., 1. - 2. * k * w))) / k;
      },
      1.0, 4);
  struct Stats {
    double mean = 0., rms = 0., sigma = 0.;
    int n = 0, tried = 0;
  };
  auto run = [&](int order) {
    DicOptions o;
    o.shape_order = order;
    const DicMatcher dic(left, right, o);
    Stats s;
    for (int y = 14; y < rows - 14; y += 3) {
      for (int x = 64; x < cols - 30; x += 3) {  // the right subset inside the image
        const double truth = disparity(x);
        const DicMatch m = dic.Refine(x, y, std::round(truth));
        ++s.tried;
        if (!m.ok) continue;
        s.mean += m.disparity - truth;
        s.rms += std::pow(m.disparity - truth, 2);
        s.sigma += m.sigma_px;
        ++s.n;
      }
    }
    s.mean /= s.n, s.rms = std::sqrt(s.rms / s.n), s.sigma /= s.n;
    return s;
  };
  const Stats a = run(1), b = run(2);
  const int r = DicOptions{}.subset_radius;
  const double predicted = 0.5 * k * r * (r + 1) / 3.;
  std::printf(
      "curved disparity (k = %g /px), %d points: order 1 mean error %+.4f px (predicted "
      "%+.4f), RMS %.4f, sigma %.4f; order 2 mean %+.4f px, RMS %.4f, sigma %.4f\n",
      k, a.n, a.mean, predicted, a.rms, a.sigma, b.mean, b.rms, b.sigma);
  EXPECT_GT(a.n, 0.995 * a.tried);  // (2 of 6322 points stop at 20 iterations with order 2)
  EXPECT_GT(b.n, 0.995 * b.tried);
  EXPECT_NEAR(a.mean, predicted, 0.25 * predicted);
  EXPECT_LT(std::abs(b.mean), 0.15 * predicted);
  EXPECT_GT(b.rms / b.sigma, 0.5);
  EXPECT_LT(b.rms / b.sigma, 2.0);
  EXPECT_GT(b.sigma, a.sigma);  // the centre value is noisier: the price of the curvature terms
}

// The same curved field on paint whose contrast changes in bands (30 px strong, 30 px faint,
// as a foreshortened or unevenly blurred texture weighs a subset's pixels unevenly): a subset
// straddling a band's edge weighs one side more, and the uniform bias k / 2 r (r + 1) / 3 is
// wrong there; each match's own response (DicMatch::curv_xx, from its gradients) is not.
// Measured when written (5921 points): mean error +0.0124 px against the uniform +0.0183, mean
// response x k +0.0128; RMS after the uniform correction 0.0149 px, after each subset's 0.0107.
TEST(DicRefine, AffineSubsetsCurvatureBiasFollowsTheirOwnGradients) {
  const int cols = 420, rows = 200;
  const double k = 1e-3, xc = 0.5 * cols;
  const auto disparity = [&](double xl) { return 6. + 0.5 * k * (xl - xc) * (xl - xc); };
  Speckle speckle(cols, rows, 12);
  for (cv::Point3d& d : speckle.dots) {
    if (std::fmod(d.x + 1000., 60.) >= 30.) d.z *= 0.15;
  }
  const cv::Mat left = speckle.Render(
      cols, rows, [](double x) { return x; }, 0.3, 3);
  const cv::Mat right = speckle.Render(
      cols, rows,
      [&](double xr) {
        const double w = xr - xc + 6.;
        return xc + (1. - std::sqrt(std::max(0., 1. - 2. * k * w))) / k;
      },
      0.3, 4);
  const DicMatcher dic(left, right, DicOptions{});
  const int r = DicOptions{}.subset_radius;
  const double uniform = 0.5 * k * r * (r + 1) / 3.;
  double own2 = 0., uniform2 = 0., response = 0., raw = 0.;
  int n = 0;
  for (int y = 14; y < rows - 14; y += 3) {
    for (int x = 64; x < cols - 30; x += 3) {
      const double truth = disparity(x);
      const DicMatch m = dic.Refine(x, y, std::round(truth));
      if (!m.ok) continue;
      const double e = m.disparity - truth;
      raw += e;
      own2 += std::pow(e - m.curv_xx * k, 2);
      uniform2 += std::pow(e - uniform, 2);
      response += m.curv_xx;
      ++n;
    }
  }
  ASSERT_GT(n, 5000);
  const double own_rms = std::sqrt(own2 / n), uniform_rms = std::sqrt(uniform2 / n);
  std::printf(
      "banded paint, %d points: mean error %+.4f px (uniform bias %+.4f), RMS after the "
      "uniform correction %.4f px, after each subset's own %.4f px; mean curv_xx %.2f "
      "(uniform %.2f)\n",
      n, raw / n, uniform, uniform_rms, own_rms, response / n, r * (r + 1) / 6.);
  EXPECT_LT(own_rms, 0.8 * uniform_rms);
  // The responses also explain the mean: the faint bands pull it well below the uniform bias.
  EXPECT_NEAR(raw / n, k * response / n, 0.1 * uniform);
  EXPECT_LT(raw / n, 0.8 * uniform);
}

// Middlebury 2003 (quarter size): ground truth disparities x 4 in disp2.pgm, 0 = unknown.
struct MiddleburyRow {
  int pixels = 0, refined = 0;
  double sgbm_rms = 0., final_rms = 0.;        // every SGBM inlier
  double sgbm_rms_refined = 0., dic_rms = 0.;  // the refined ones
};

MiddleburyRow RefineMiddlebury(const std::string& scene, const DicOptions& options) {
  const std::string dir = std::string(TUBESCOPE_TEST_DATA_DIR) + "/stereo/" + scene + "/";
  const cv::Mat left = cv::imread(dir + "im2.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "im6.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat truth = cv::imread(dir + "disp2.pgm", cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(left.empty() || right.empty() || truth.empty()) << dir;
  const int block = 5;
  auto sgbm = cv::StereoSGBM::create(0, 64, block, 8 * block * block, 32 * block * block, 1, 0, 10,
                                     100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat disp16, coarse;
  sgbm->compute(left, right, disp16);
  disp16.convertTo(coarse, CV_32F, 1. / 16.);
  const DicMatcher dic(left, right, options);
  MiddleburyRow row;
  for (int y = 0; y < left.rows; y += 2) {
    for (int x = 0; x < left.cols; x += 2) {
      const int t = truth.at<uchar>(y, x);
      const double d0 = coarse.at<float>(y, x);
      if (t == 0 || !(d0 > 0.)) continue;
      const double gt = t / 4.;
      if (std::abs(d0 - gt) >= 1.) continue;  // SGBM's inliers only
      const DicMatch m = dic.RefineFromMap(x, y, coarse);
      const double d = m.ok ? m.disparity : d0;
      ++row.pixels;
      row.sgbm_rms += (d0 - gt) * (d0 - gt);
      row.final_rms += (d - gt) * (d - gt);
      if (m.ok) {
        ++row.refined;
        row.sgbm_rms_refined += (d0 - gt) * (d0 - gt);
        row.dic_rms += (d - gt) * (d - gt);
      }
    }
  }
  row.sgbm_rms = std::sqrt(row.sgbm_rms / std::max(1, row.pixels));
  row.final_rms = std::sqrt(row.final_rms / std::max(1, row.pixels));
  row.sgbm_rms_refined = std::sqrt(row.sgbm_rms_refined / std::max(1, row.refined));
  row.dic_rms = std::sqrt(row.dic_rms / std::max(1, row.refined));
  return row;
}

TEST(DicRefine, LowersSgbmsDisparityErrorOnMiddleburyPairs) {
  // Middlebury's scenes are full of depth edges and fine non-speckle texture: small subsets
  // (11 x 11) measured best there (9 x 9 to 21 x 21 tried, docs/analysis.md).
  DicOptions o;
  o.subset_radius = 5;
  std::printf(
      "| scene | SGBM inliers | refined | SGBM RMS | with refinement | on the refined: SGBM | DIC "
      "|\n");
  for (const char* scene : {"middlebury-2003-cones", "middlebury-2003-teddy"}) {
    const MiddleburyRow r = RefineMiddlebury(scene, o);
    std::printf("| %s | %d | %d | %.3f | %.3f | %.3f | %.3f |\n", scene, r.pixels, r.refined,
                r.sgbm_rms, r.final_rms, r.sgbm_rms_refined, r.dic_rms);
    EXPECT_GT(r.refined, r.pixels / 4) << scene;
    EXPECT_LT(r.final_rms, r.sgbm_rms) << scene;
  }
}

}  // namespace
}  // namespace tubescope
