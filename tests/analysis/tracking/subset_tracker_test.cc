// Material points followed by IC-GN against the reference: on a speckle image deformed by a
// known smooth field, every point lands where the field moved it, its shape is the field's
// gradient, its sigma is the spread that image noise gives, and points that cannot be followed
// (painted over, at the edge, on a blank surface) are lost with their reason.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cmath>
#include <random>

#include "analysis/tracking/camera_tracks.h"

namespace tubescope {
namespace {

struct Blob {
  double x, y, s, a;
};

std::vector<Blob> Speckle(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-10., w + 10.), uy(-10., h + 10.), us(1.2, 2.6),
      ua(-90., 90.);
  std::vector<Blob> b(static_cast<std::size_t>(w * h / 14));
  for (Blob& k : b) k = {ux(rng), uy(rng), us(rng), ua(rng)};
  return b;
}

// The paint at material point (X, Y) (reference pixels).
double Paint(const std::vector<Blob>& blobs, double X, double Y) {
  double v = 128.;
  for (const Blob& k : blobs) {
    const double dx = X - k.x, dy = Y - k.y;
    if (std::abs(dx) > 4. * k.s || std::abs(dy) > 4. * k.s) continue;
    v += k.a * std::exp(-(dx * dx + dy * dy) / (2. * k.s * k.s));
  }
  return std::clamp(v, 0., 255.);
}

// The deformation: x = X + t + A (X - c) + 0.5 q (X - cx)^2 along x.
struct Field {
  double tx = 3.3, ty = -1.7, a = 0.01, b = 0.004, c = -0.003, d = -0.006, q = 2e-5;
  double cx = 150., cy = 110.;
  Eigen::Vector2d Map(double X, double Y) const {
    const double dx = X - cx, dy = Y - cy;
    return {X + tx + a * dx + b * dy + 0.5 * q * dx * dx, Y + ty + c * dx + d * dy};
  }
  Eigen::Vector2d Inverse(double x, double y) const {  // fixed point: the field is small
    Eigen::Vector2d P(x, y);
    for (int i = 0; i < 50; ++i) P += Eigen::Vector2d(x, y) - Map(P.x(), P.y());
    return P;
  }
};

cv::Mat Render(const std::vector<Blob>& blobs, int w, int h, const Field* field, double noise,
               unsigned seed) {
  cv::Mat img(h, w, CV_32F);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0., noise);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector2d P = field ? field->Inverse(x, y) : Eigen::Vector2d(x, y);
      img.at<float>(y, x) =
          static_cast<float>(Paint(blobs, P.x(), P.y()) + (noise > 0. ? n(rng) : 0.));
    }
  }
  return img;
}

std::vector<cv::Point> Grid(int w, int h, int margin, int step) {
  std::vector<cv::Point> g;
  for (int y = margin; y < h - margin; y += step)
    for (int x = margin; x < w - margin; x += step) g.emplace_back(x, y);
  return g;
}

constexpr int kW = 300, kH = 220;

TEST(SubsetTracker, FollowsASmoothDeformationToAHundredthOfAPixel) {
  const auto blobs = Speckle(kW, kH, 1);
  const Field f;
  const ReferenceSubsets ref(Render(blobs, kW, kH, nullptr, 0., 0), Grid(kW, kH, 30, 20));
  const SubsetTracker tracker(ref, Render(blobs, kW, kH, &f, 0., 0));
  const SubsetWarp start{3., -2.};  // e.g. the previous frame's solution, rounded
  double worst = 0., worst_gradient = 0.;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const TrackedPoint p = tracker.Track(i, start);
    ASSERT_TRUE(p.ok()) << i << ": " << ToString(p.status);
    const cv::Point c = ref.centre(i);
    const Eigen::Vector2d truth = f.Map(c.x, c.y);
    worst = std::max(worst, std::hypot(c.x + p.warp.u - truth.x(), c.y + p.warp.v - truth.y()));
    const double ux_true = f.a + f.q * (c.x - f.cx);
    worst_gradient =
        std::max({worst_gradient, std::abs(p.warp.ux - ux_true), std::abs(p.warp.uy - f.b),
                  std::abs(p.warp.vx - f.c), std::abs(p.warp.vy - f.d)});
    EXPECT_GT(p.zncc, 0.999);
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(worst_gradient, 1e-3);
}

TEST(SubsetTracker, SigmaIsTheSpreadThatImageNoiseGives) {
  const auto blobs = Speckle(kW, kH, 2);
  const Field f;
  const ReferenceSubsets ref(Render(blobs, kW, kH, nullptr, 2., 11), Grid(kW, kH, 30, 12));
  const SubsetTracker tracker(ref, Render(blobs, kW, kH, &f, 2., 12));
  double sum_e2 = 0., sum_s2 = 0.;
  int n = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const TrackedPoint p = tracker.Track(i, SubsetWarp{3., -2.});
    ASSERT_TRUE(p.ok()) << ToString(p.status);
    const cv::Point c = ref.centre(i);
    const Eigen::Vector2d truth = f.Map(c.x, c.y);
    sum_e2 += std::pow(c.x + p.warp.u - truth.x(), 2) + std::pow(c.y + p.warp.v - truth.y(), 2);
    sum_s2 += p.sigma_u_px * p.sigma_u_px + p.sigma_v_px * p.sigma_v_px;
    ++n;
  }
  const double rms = std::sqrt(sum_e2 / n), sigma = std::sqrt(sum_s2 / n);
  std::printf("noise 2 grey levels: RMS position error %.4f px, RMS sigma %.4f px (%d points)\n",
              rms, sigma, n);
  EXPECT_GT(rms, 0.5 * sigma);
  EXPECT_LT(rms, 2. * sigma);
  EXPECT_LT(rms, 0.05);
}

TEST(SubsetTracker, PointsThatCannotBeFollowedAreLostWithTheirReason) {
  const auto blobs = Speckle(kW, kH, 3);
  cv::Mat reference = Render(blobs, kW, kH, nullptr, 0., 0);
  reference(cv::Rect(200, 20, 60, 60)).setTo(90.f);  // a blank patch: nothing to follow
  const Field f;
  cv::Mat later = Render(blobs, kW, kH, &f, 0., 0);
  const auto other = Speckle(kW, kH, 99);  // flaked paint: another pattern there
  for (int y = 120; y < 200; ++y)
    for (int x = 40; x < 120; ++x) later.at<float>(y, x) = static_cast<float>(Paint(other, x, y));
  const std::vector<cv::Point> points = {{50, 50}, {230, 50}, {80, 160}, {5, 100}};
  const ReferenceSubsets ref(reference, points);
  EXPECT_EQ(ref.usable(1), TrackStatus::kFlat);
  EXPECT_EQ(ref.usable(3), TrackStatus::kOutside);
  const SubsetTracker tracker(ref, later);
  const SubsetWarp start{3., -2.};
  EXPECT_TRUE(tracker.Track(0, start).ok());
  EXPECT_EQ(tracker.Track(1, start).status, TrackStatus::kFlat);
  const TrackedPoint flaked = tracker.Track(2, start);
  EXPECT_FALSE(flaked.ok()) << flaked.zncc;
  EXPECT_EQ(tracker.Track(3, start).status, TrackStatus::kOutside);
  // A start far from the truth converges elsewhere or not at all: never reported as followed
  // beyond the search.
  const TrackedPoint far = tracker.Track(0, SubsetWarp{9., 4.});
  EXPECT_FALSE(far.ok() && std::hypot(far.warp.u - 3.3, far.warp.v + 1.7) > 0.1);
}

// Paint partly flaked (a quarter of another pattern blended in) still correlates above the ZNCC
// limit, but its residual is far beyond the noise's: with a residual limit it is lost as a
// changed pattern, while a point on intact paint stays followed.
TEST(SubsetTracker, AChangedPatternIsLostByItsResidualWithALimitSet) {
  const auto blobs = Speckle(kW, kH, 6);
  const Field f;
  cv::Mat later = Render(blobs, kW, kH, &f, 2., 22);
  const auto other = Speckle(kW, kH, 98);
  for (int y = 120; y < 200; ++y) {
    for (int x = 40; x < 120; ++x) {
      float& v = later.at<float>(y, x);
      v = static_cast<float>(0.75 * v + 0.25 * Paint(other, x, y));
    }
  }
  const std::vector<cv::Point> points = {{200, 60}, {80, 160}};
  const cv::Mat reference = Render(blobs, kW, kH, nullptr, 2., 21);
  const SubsetWarp start{3., -2.};
  TrackOptions unlimited;
  unlimited.max_residual_ratio = 0.;
  const ReferenceSubsets plain(reference, points, unlimited);
  const SubsetTracker without(plain, later);
  const TrackedPoint blended = without.Track(1, start);
  ASSERT_TRUE(blended.ok()) << ToString(blended.status) << " " << blended.zncc;
  EXPECT_TRUE(without.Track(0, start).ok());
  TrackOptions limited;
  limited.max_residual_ratio = 2.;
  const ReferenceSubsets strict(reference, points, limited);
  const SubsetTracker with(strict, later);
  EXPECT_TRUE(with.Track(0, start).ok());
  EXPECT_EQ(with.Track(1, start).status, TrackStatus::kChanged);
  // Its sigma without the limit says how far beyond the noise its residual was.
  const TrackedPoint intact = without.Track(0, start);
  EXPECT_GT(blended.sigma_u_px, 2. * intact.sigma_u_px);
}

TEST(CameraTracks, AGridInTheMaskKeepsEverySubsetInsideIt) {
  cv::Mat mask = cv::Mat::zeros(100, 120, CV_8U);
  mask(cv::Rect(20, 10, 60, 50)).setTo(255);
  const std::vector<cv::Point> grid = GridInMask(mask, 10, 5);
  ASSERT_FALSE(grid.empty());
  for (const cv::Point& p : grid) {
    EXPECT_GE(p.x - 5, 20);
    EXPECT_LE(p.x + 5, 79);
    EXPECT_GE(p.y - 5, 10);
    EXPECT_LE(p.y + 5, 59);
  }
  EXPECT_EQ(grid.size(), 5u * 4u);  // x 25..75, y 15..55 by 10
}

TEST(CameraTracks, ALostPointIsFoundAgainOnceItsPaintIsBack) {
  const auto blobs = Speckle(kW, kH, 4);
  const Field f;
  const cv::Mat later = Render(blobs, kW, kH, &f, 0., 0);
  cv::Mat covered = later.clone();
  covered(cv::Rect(40, 40, 60, 60)).setTo(128.f);  // a hand in front of the specimen
  CameraTracks tracks(Render(blobs, kW, kH, nullptr, 0., 0),
                      std::vector<cv::Point>{{70, 70}, {200, 120}});
  const CameraTrackFrame a = tracks.Next(1, covered);
  EXPECT_EQ(a.tracked, 1);
  EXPECT_EQ(a.lost, 1);
  EXPECT_FALSE(a.points[0].ok());
  const CameraTrackFrame b = tracks.Next(2, later);
  EXPECT_EQ(b.tracked, 2);
  const Eigen::Vector2d truth = f.Map(70., 70.);
  EXPECT_NEAR(70. + b.points[0].warp.u, truth.x(), 0.01);
  EXPECT_NEAR(70. + b.points[0].warp.v, truth.y(), 0.01);
}

// A motion between frames beyond IC-GN's reach (9 px, three times the jump limit): the pilots
// (one point per 48 px cell) are searched for, every other point starts from their motion, so
// every point lands where the field moved it and only the pilots were searched.
TEST(CameraTracks, AMotionBeyondIcgnsReachIsFollowedFromAFewSearchedPilots) {
  const auto blobs = Speckle(kW, kH, 6);
  Field f;
  f.tx = 9.3;
  f.ty = -6.2;
  const std::vector<cv::Point> centres = Grid(kW, kH, 40, 10);
  CameraTracks tracks(Render(blobs, kW, kH, nullptr, 0., 0), centres);
  const CameraTrackFrame out = tracks.Next(1, Render(blobs, kW, kH, &f, 0., 0));
  ASSERT_EQ(out.tracked, static_cast<int>(centres.size()));
  const int cells = (kW / 48 + 1) * (kH / 48 + 1);
  EXPECT_GT(out.searched, 0);
  EXPECT_LE(out.searched, cells);
  EXPECT_LT(5 * out.searched, static_cast<int>(centres.size()));
  EXPECT_LT(out.iterations, 10 * static_cast<long long>(centres.size()));
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Vector2d truth = f.Map(centres[i].x, centres[i].y);
    EXPECT_NEAR(centres[i].x + out.points[i].warp.u, truth.x(), 0.01) << i;
    EXPECT_NEAR(centres[i].y + out.points[i].warp.v, truth.y(), 0.01) << i;
  }
}

}  // namespace
}  // namespace tubescope

namespace tubescope {
namespace {

// A reference update: the points followed into a middle frame are taken from its image, so the
// last frame is matched against the middle one, and every point still lands where the field
// moved it from the first reference, with a larger sigma (the middle's carried on). A point
// lost in the middle frame is dropped.
TEST(CameraTracks, AReferenceUpdateChainsThePointsThroughTheFrameItMovesTo) {
  const auto blobs = Speckle(kW, kH, 5);
  Field full;
  full.tx = 6.1;
  full.a = 0.03;
  Field half = full;
  half.tx *= 0.5, half.ty *= 0.5, half.a *= 0.5, half.b *= 0.5, half.c *= 0.5, half.d *= 0.5,
      half.q *= 0.5;
  const std::vector<cv::Point> centres = Grid(kW, kH, 40, 30);
  CameraTracks tracks(Render(blobs, kW, kH, nullptr, 1., 1), centres);
  cv::Mat middle = Render(blobs, kW, kH, &half, 1., 2);
  cv::Mat covered = middle.clone();
  covered(cv::Rect(centres[0].x - 15, centres[0].y - 15, 30, 30)).setTo(128.f);
  const CameraTrackFrame at_middle = tracks.Next(1, covered);
  ASSERT_FALSE(at_middle.points[0].ok());
  ASSERT_EQ(at_middle.tracked, static_cast<int>(centres.size()) - 1);
  const CameraTracks direct = tracks;
  tracks.Rebase(covered, 1);
  EXPECT_EQ(tracks.chain().reference_frame, 1);
  const cv::Mat last = Render(blobs, kW, kH, &full, 1., 3);
  CameraTracks direct_copy = direct;
  const CameraTrackFrame straight = direct_copy.Next(2, last);
  const CameraTrackFrame chained = tracks.Next(2, last);
  EXPECT_EQ(chained.points[0].status, TrackStatus::kDropped);
  double worst = 0.;
  for (std::size_t i = 1; i < centres.size(); ++i) {
    ASSERT_TRUE(chained.points[i].ok()) << i;
    const Eigen::Vector2d truth = full.Map(centres[i].x, centres[i].y);
    worst = std::max(worst, (tracks.Position(i, chained.points[i].warp) - truth).norm());
    ASSERT_TRUE(straight.points[i].ok()) << i;
    EXPECT_GT(chained.points[i].sigma_u_px, straight.points[i].sigma_u_px) << i;
  }
  EXPECT_LT(worst, 0.05);
}

}  // namespace
}  // namespace tubescope
