// The calibration draws of analysis/uncertainty/uncertainty.h. The re-triangulation reproduces a
// point exactly; a drawn calibration moves the points as the linearized triangulation predicts
// from the covariance (the sampler's square root and its use are right); no covariance, no
// movement.
#include "analysis/uncertainty/uncertainty.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <cstdio>

#include "calibration/calibration_covariance.h"
#include "tests/testing/example_pair.h"

namespace tubescope {
namespace {

// A pair 1.5 m from a tube-sized patch of points and the world board: the left camera 1.5 m
// in front of the board's plane (world z = 0) looking along +z at its middle, the right one
// 330 mm to its side and turned towards it.
Eigen::Isometry3d WorldFromLeft() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(100., 62.5, -1500.);
  return T;
}

Eigen::VectorXd Parameters() { return testing::ExamplePairParameters(); }
Eigen::MatrixXd Covariance() { return testing::ExamplePairCovariance(); }

Eigen::Isometry3d RightFromLeft(const Eigen::VectorXd& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d aa = p.segment<3>(18);
  T.linear() = Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix();
  T.translation() = p.segment<3>(21);
  return T;
}

// The calibration and rig the sampler reads: one pair "A" with `covariance` (may be empty).
struct PairSetup {
  Calibration cal;
  Rig rig;
};
PairSetup MakePairSetup(const Eigen::MatrixXd& covariance) {
  const Eigen::VectorXd p = Parameters();
  PairSetup s;
  for (int side = 0; side < 2; ++side) {
    CameraCalibration c;
    c.id = side ? "R" : "L";
    c.image_size = cv::Size(1600, 1200);
    const int o = side * 9;
    c.K = (cv::Mat_<double>(3, 3) << p[o], 0., p[o + 2], 0., p[o + 1], p[o + 3], 0., 0., 1.);
    c.dist = (cv::Mat_<double>(1, 5) << p[o + 4], p[o + 5], p[o + 6], p[o + 7], p[o + 8]);
    c.T_world_cam = side ? WorldFromLeft() * RightFromLeft(p).inverse() : WorldFromLeft();
    s.cal.cameras.push_back(c);
  }
  PairCalibration pc;
  pc.id = "A", pc.left = "L", pc.right = "R";
  pc.T_right_left = RightFromLeft(p);
  if (covariance.size() > 0) cv::eigen2cv(covariance, pc.covariance);
  s.cal.pairs.push_back(pc);
  StereoPair sp;
  sp.id = "A";
  s.rig.pairs.push_back(sp);
  return s;
}

std::vector<Eigen::Vector3f> Patch() {
  std::vector<Eigen::Vector3f> pts;
  for (int i = -5; i <= 5; ++i) {
    for (int j = -5; j <= 5; ++j)
      pts.emplace_back(100.f + 20.f * i, 62.5f + 30.f * j, 300.f + 2.f * i * i);
  }
  return pts;
}

// The pixels of world (= left camera) points in both cameras of Parameters().
void Project(const std::vector<Eigen::Vector3f>& pts, std::vector<Eigen::Vector2d>* l,
             std::vector<Eigen::Vector2d>* r) {
  const Eigen::VectorXd p = Parameters();
  const PairSetup s = MakePairSetup({});
  for (int side = 0; side < 2; ++side) {
    std::vector<cv::Point3d> in;
    for (const Eigen::Vector3f& q : pts) {
      const Eigen::Vector3d x = WorldFromLeft().inverse() * q.cast<double>();
      const Eigen::Vector3d c = side ? RightFromLeft(p) * x : x;
      in.emplace_back(c.x(), c.y(), c.z());
    }
    std::vector<cv::Point2d> out;
    const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
    cv::projectPoints(in, zero, zero, s.cal.cameras[side].K, s.cal.cameras[side].dist, out);
    for (const cv::Point2d& q : out) (side ? r : l)->emplace_back(q.x, q.y);
  }
}

TEST(Uncertainty, TriangulationWithTheParametersReproducesThePoints) {
  const std::vector<Eigen::Vector3f> pts = Patch();
  std::vector<Eigen::Vector2d> l, r;
  Project(pts, &l, &r);
  const std::vector<Eigen::Vector3d> back = TriangulateWithParameters(Parameters(), l, r);
  ASSERT_EQ(back.size(), pts.size());
  double worst = 0.;
  for (std::size_t i = 0; i < pts.size(); ++i)
    worst = std::max(worst, (WorldFromLeft() * back[i] - pts[i].cast<double>()).norm());
  EXPECT_LT(worst, 1e-4) << "mm";
}

TEST(Uncertainty, DrawsMoveThePointsAsTheLinearizedCovariancePredicts) {
  const Eigen::MatrixXd C = Covariance();
  const PairSetup s = MakePairSetup(C);
  CalibrationSampler sampler(s.cal, s.rig);
  ASSERT_EQ(sampler.pairs(), std::vector<std::string>{"A"});
  const std::vector<Eigen::Vector3f> pts = Patch();
  sampler.SetClouds({{"A", pts}});
  const Eigen::VectorXd p = sampler.Nominal("A");
  const std::vector<Eigen::Vector3f> same = sampler.Moved("A", p);
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_LT((same[i] - pts[i]).norm(), 1e-4f);
  // The linear prediction: the moved points' Jacobian (3 x 24 each) by central differences.
  const std::size_t probes[] = {0, 60, 120};
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> J(
      std::size(probes), Eigen::MatrixXd::Zero(3, kPairParameters));
  for (int k = 0; k < kPairParameters; ++k) {
    const double h = 1e-2 * std::sqrt(C(k, k));
    Eigen::VectorXd a = p, b = p;
    a[k] += h, b[k] -= h;
    const auto pa = sampler.Moved("A", a), pb = sampler.Moved("A", b);
    for (std::size_t i = 0; i < std::size(probes); ++i)
      J[i].col(k) = (pa[probes[i]] - pb[probes[i]]).cast<double>() / (2. * h);
  }
  std::mt19937_64 rng(7);
  const int n = 3000;  // the sampled sigma within ~1.3 % of the true one
  std::vector<Eigen::Vector3d> sum2(std::size(probes), Eigen::Vector3d::Zero());
  for (int k = 0; k < n; ++k) {
    const PairClouds d = sampler.Draw(rng);
    for (std::size_t i = 0; i < std::size(probes); ++i) {
      const Eigen::Vector3d e = (d.at("A")[probes[i]] - pts[probes[i]]).cast<double>();
      sum2[i] += e.cwiseProduct(e);
    }
  }
  for (std::size_t i = 0; i < std::size(probes); ++i) {
    const Eigen::Vector3d predicted = (J[i] * C * J[i].transpose()).diagonal().cwiseSqrt();
    const Eigen::Vector3d sampled = (sum2[i] / n).cwiseSqrt();
    std::printf("point %zu: sigma x y z sampled %.4f %.4f %.4f, linear %.4f %.4f %.4f mm\n",
                probes[i], sampled.x(), sampled.y(), sampled.z(), predicted.x(), predicted.y(),
                predicted.z());
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(sampled[c], predicted[c], 0.08 * predicted[c] + 1e-4) << c;
  }
}

// The gauge is the world board: a drawn calibration measures the board where it is, so points
// on it barely move while the same draw moves points half a metre behind it.
TEST(Uncertainty, TheWorldBoardHoldsItsPlaceInEveryDraw) {
  const PairSetup s = MakePairSetup(Covariance());
  CalibrationSampler sampler(s.cal, s.rig);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i <= 4; ++i) pts.emplace_back(50.f * i, 62.5f, 0.f);    // on the board
  for (int i = 0; i <= 4; ++i) pts.emplace_back(50.f * i, 62.5f, 500.f);  // behind it
  sampler.SetClouds({{"A", pts}});
  std::mt19937_64 rng(3);
  double on = 0., off = 0.;
  for (int k = 0; k < 200; ++k) {
    const auto d = sampler.Draw(rng).at("A");
    for (int i = 0; i < 5; ++i) {
      on += (d[i] - pts[i]).squaredNorm();
      off += (d[5 + i] - pts[5 + i]).squaredNorm();
    }
  }
  on = std::sqrt(on / 1000.), off = std::sqrt(off / 1000.);
  std::printf("RMS movement on the board %.4f mm, 0.5 m behind it %.4f mm\n", on, off);
  EXPECT_LT(on, 0.2 * off);
}

// With the calibration's joint covariance (world_covariance), the world frame is the board
// view's pose drawn with the cameras: here only the board's position in the left camera is
// uncertain (0.2 mm a coordinate), so every draw moves the whole cloud rigidly by minus that
// change (the left camera looks along the world's axes).
TEST(Uncertainty, WithAWorldCovarianceTheBoardsPoseIsDrawnWithTheCameras) {
  PairSetup s = MakePairSetup(Covariance());
  Eigen::MatrixXd joint = Eigen::MatrixXd::Zero(kGaugeParameters, kGaugeParameters);
  joint.bottomRightCorner<3, 3>() = 0.04 * Eigen::Matrix3d::Identity();
  cv::eigen2cv(joint, s.cal.pairs[0].world_covariance);
  CalibrationSampler sampler(s.cal, s.rig);
  const std::vector<Eigen::Vector3f> pts = Patch();
  sampler.SetClouds({{"A", pts}});
  std::mt19937_64 rng(5);
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  double spread = 0.;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const auto d = sampler.Draw(rng).at("A");
    const Eigen::Vector3f first = d[0] - pts[0];
    sum2 += first.cast<double>().cwiseAbs2();
    for (std::size_t i = 1; i < pts.size(); ++i)
      spread = std::max(spread, double((d[i] - pts[i] - first).norm()));
  }
  const Eigen::Vector3d rms = (sum2 / n).cwiseSqrt();
  std::printf("rigid movement RMS %.4f %.4f %.4f mm, largest difference inside a draw %.2e mm\n",
              rms.x(), rms.y(), rms.z(), spread);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(rms[c], 0.2, 0.02) << c;  // 400 draws: ~3.5 %
  EXPECT_LT(spread, 1e-3);
}

// A displacement's calibration part: both places are moved by the same drawn calibration, so a
// point that did not move has none, the part grows with the displacement (what moves both
// places alike cancels), and it stays far below the places' own calibration sigma.
TEST(Uncertainty, ADisplacementsCalibrationPartGrowsWithItAndCancelsTheCommonPart) {
  const PairSetup s = MakePairSetup(Covariance());
  CalibrationSampler sampler(s.cal, s.rig);
  const std::vector<Eigen::Vector3f> pts = Patch();
  std::map<std::string, PlacePairs> still, small, large;
  for (const Eigen::Vector3f& q : pts) {
    const Eigen::Vector3d x = q.cast<double>();
    for (auto* m : {&still, &small, &large}) (*m)["A"].reference.push_back(x);
    still["A"].current.push_back(x);
    small["A"].current.push_back(x + Eigen::Vector3d(1., 0.5, -2.));
    large["A"].current.push_back(x + Eigen::Vector3d(4., 2., -8.));
  }
  const int n = 400;
  auto rms = [&](const std::map<std::string, PlacePairs>& m) {
    const auto cov = DisplacementCovariances(sampler, m, n, 11).at("A");
    double t = 0.;
    for (const Eigen::Matrix3d& c : cov) t += c.trace();
    return std::sqrt(t / static_cast<double>(cov.size()));
  };
  const double none = rms(still), a = rms(small), b = rms(large);
  // The places' own calibration sigma, for scale.
  sampler.SetClouds({{"A", pts}});
  std::mt19937_64 rng(11);
  double own = 0.;
  for (int k = 0; k < n; ++k) {
    const auto d = sampler.Draw(rng).at("A");
    for (std::size_t i = 0; i < pts.size(); ++i) own += (d[i] - pts[i]).squaredNorm();
  }
  own = std::sqrt(own / (n * static_cast<double>(pts.size())));
  std::printf(
      "displacement calibration sigma: still %.2e, 2.3 mm %.2e, 9.2 mm %.2e; places %.4f mm\n",
      none, a, b, own);
  EXPECT_LT(none, 1e-9);
  EXPECT_GT(a, 0.);
  EXPECT_NEAR(b / a, 4., 0.4);  // linear in the displacement
  EXPECT_LT(b, 0.1 * own);
  // No covariance, or fewer than two draws: zero.
  const PairSetup bare = MakePairSetup({});
  CalibrationSampler none_sampler(bare.cal, bare.rig);
  EXPECT_EQ(DisplacementCovariances(none_sampler, large, n, 11).at("A")[0].trace(), 0.);
  EXPECT_EQ(DisplacementCovariances(sampler, large, 1, 11).at("A")[0].trace(), 0.);
}

TEST(Uncertainty, WithoutACovarianceNothingIsDrawn) {
  const PairSetup s = MakePairSetup({});
  CalibrationSampler sampler(s.cal, s.rig);
  EXPECT_TRUE(sampler.pairs().empty());
}

TEST(Uncertainty, DrawRmsIsAboutTheNominalValueAndSkipsFailedDraws) {
  EXPECT_FALSE(DrawRms(1., {2.}).has_value());
  EXPECT_FALSE(DrawRms(1., {std::nullopt, 2., std::nullopt}).has_value());
  EXPECT_NEAR(*DrawRms(1., {2., std::nullopt, 0.}), 1., 1e-12);
  EXPECT_NEAR(*DrawRms(0., {3., 4.}), std::sqrt(12.5), 1e-12);
}

TEST(Uncertainty, BudgetTotalsInQuadratureAndNamesTheLargestPart) {
  SigmaBudget b{.calibration_mm = 0.03, .matching_mm = 0.004, .stagger_mm = 0.04, .fit_mm = 0.};
  EXPECT_NEAR(b.Total(), std::sqrt(0.03 * 0.03 + 0.004 * 0.004 + 0.04 * 0.04), 1e-12);
  EXPECT_EQ(b.Dominant(), "stagger");
}

}  // namespace
}  // namespace tubescope
