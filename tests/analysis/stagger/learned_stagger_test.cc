// The learned stagger's input, augmentation and network, on synthetic arcs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "analysis/fit/circle_fit.h"
#include "analysis/processing/stagger_training.h"
#include "analysis/stagger/learned_stagger.h"
#include "analysis/stagger/stagger_net.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

// Two arcs of a circle of radius r (stagger frame: x, h, z), pair A facing -x, pair B facing +x
// with its points moved by -shift (as a pair that moved by `shift` reconstructs them).
StaggerSample Arcs(double r, const Eigen::Vector2d& shift, unsigned seed, int n = 3000) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0., 1.);
  std::normal_distribution<double> noise(0., 0.03);
  StaggerSample s;
  s.shift = shift;
  for (int pair = 0; pair < 2; ++pair) {
    for (int i = 0; i < n; ++i) {
      const double t = (pair == 0 ? std::numbers::pi : 0.) + (u(rng) - 0.5) * 2.2;
      const double rr = r + noise(rng);
      Eigen::Vector3f p(static_cast<float>(40. + rr * std::cos(t)),
                        static_cast<float>(300. + 350. * u(rng)),
                        static_cast<float>(-20. + rr * std::sin(t)));
      if (pair == 1) {
        p.x() -= static_cast<float>(shift.x());
        p.z() -= static_cast<float>(shift.y());
      }
      (pair == 0 ? s.cloud.reference : s.cloud.moved).push_back(p);
    }
  }
  return s;
}

double RadiusSpread(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& b) {
  KasaCircle k;
  for (const auto* set : {&a, &b})
    for (const Eigen::Vector3f& p : *set) k.Add({p.x(), p.z()});
  const Eigen::Vector3d c = k.Solve();
  double worst = 0.;
  for (const auto* set : {&a, &b}) {
    for (const Eigen::Vector3f& p : *set)
      worst = std::max(worst, std::abs(std::hypot(p.x() - c.x(), p.z() - c.y()) - c.z()));
  }
  return worst;
}

// A network small enough to train in seconds.
StaggerNetConfig SmallNet() {
  StaggerNetConfig c;
  c.points_per_pair = 128;
  c.centroids1 = 64;
  c.centroids2 = 16;
  c.width = 16;
  return c;
}

TEST(LearnedStagger, AugmentMovesThePairByTheShiftItReturns) {
  const StaggerSample s = Arcs(100., {2.5, -1.}, 1);
  AugmentOptions o;
  o.bulge_probability = 0.;
  o.max_noise_mm = 0.;
  o.min_keep = 1.;
  std::mt19937 rng(3);
  for (int k = 0; k < 5; ++k) {
    Eigen::Vector2d shift;
    StaggerCloud c = Augment(s, o, rng, shift);
    ASSERT_LE(shift.norm(), o.max_shift_mm);
    EXPECT_GT(RadiusSpread(c.reference, c.moved), 0.15 * shift.norm());  // off the circle
    for (Eigen::Vector3f& p : c.moved) {
      p.x() += static_cast<float>(shift.x());
      p.z() += static_cast<float>(shift.y());
    }
    // Put back by the returned shift, both pairs lie on one circle again (noise 0.03 mm).
    EXPECT_LT(RadiusSpread(c.reference, c.moved), 0.2) << "draw " << k;
  }
}

TEST(LearnedStagger, InputIsNormalizedByTheJointCircle) {
  const StaggerSample s = Arcs(150., {0., 0.}, 2);
  std::mt19937 rng(1);
  const StaggerNetInput in = MakeNetInput(s.cloud, 256, rng);
  ASSERT_EQ(in.points, 512);
  ASSERT_EQ(in.xyz.size(), 512u * 3);
  ASSERT_EQ(in.features.size(), 512u * kStaggerFeatures);
  for (int i = 0; i < in.points; ++i) {
    const double r = std::hypot(in.xyz[3 * i], in.xyz[3 * i + 2]);
    EXPECT_NEAR(r, 1., 0.002);                                                 // unit radius
    EXPECT_NEAR(in.features[kStaggerFeatures * i], i < 256 ? 1. : -1., 1e-9);  // pair sign
    EXPECT_LT(std::abs(in.features[kStaggerFeatures * i + 1]),
              0.15 / kResidualScaleMm);                          // residual / scale
    EXPECT_LE(std::abs(in.xyz[3 * i + 1]), 175. / 150. + 1e-3);  // height about the middle
  }
}

TEST(LearnedStagger, ModelRoundTripsAndBadFilesAreNamed) {
  const StaggerNetConfig c = SmallNet();
  const auto net = StaggerNet::Create(c, 5);
  const StaggerSample s = Arcs(100., {1., 1.}, 4);
  std::mt19937 rng(1);
  const StaggerNetInput in = MakeNetInput(s.cloud, 128, rng);
  const fs::path dir = fs::temp_directory_path() / "tubescope_learned_stagger_test";
  fs::create_directories(dir);
  net->Save(dir / "m.pt");
  const auto back = StaggerNet::Load(dir / "m.pt");
  EXPECT_EQ(back->config().points_per_pair, 128);
  EXPECT_EQ(back->config().width, 16);
  EXPECT_EQ(back->parameters(), net->parameters());
  EXPECT_EQ(back->Predict({in})[0], net->Predict({in})[0]);  // the same digits
  std::ofstream(dir / "junk.pt") << "not a model";
  try {
    StaggerNet::Load(dir / "junk.pt");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.pt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StaggerNet::Load(dir / "missing.pt"), Error);
  fs::remove_all(dir);
}

// The optimizer step works: a small network fits a fixed batch of 8 augmented frames (shifts up
// to 6 mm) to a small fraction of their shifts in 150 steps; TrainStagger's loop, validation and
// saving run in tests/app/stagger_learned_cli_test.cc, the shipped model's accuracy on held-out
// records there and in the bench (docs/stagger-learned.md).
TEST(LearnedStagger, TrainStepFitsAFixedBatch) {
  const StaggerNetConfig c = SmallNet();
  const auto net = StaggerNet::Create(c, 5);
  AugmentOptions o;
  o.max_shift_mm = 6.;
  std::mt19937 rng(2);
  std::vector<StaggerNetInput> batch;
  std::vector<Eigen::Vector2d> shifts;
  for (unsigned k = 0; k < 8; ++k) {
    Eigen::Vector2d shift;
    const StaggerCloud cloud = Augment(Arcs(80. + 10. * k, {0., 0.}, 20 + k, 1000), o, rng, shift);
    batch.push_back(MakeNetInput(cloud, c.points_per_pair, rng));
    shifts.push_back(shift);
  }
  auto median_error = [&] {
    const auto p = net->Predict(batch);
    std::vector<double> e;
    for (std::size_t i = 0; i < p.size(); ++i) e.push_back((p[i] - shifts[i]).norm());
    std::sort(e.begin(), e.end());
    return e[e.size() / 2];
  };
  const double before = median_error();
  double loss_first = 0., loss_last = 0.;
  for (int step = 0; step < 150; ++step) {
    const double loss = net->TrainStep(batch, shifts, 3e-3);
    if (step == 0) loss_first = loss;
    loss_last = loss;
  }
  const double after = median_error();
  std::printf("fixed batch: median error %.3f mm before, %.3f mm after; loss %.4f -> %.4f\n",
              before, after, loss_first, loss_last);
  EXPECT_LT(loss_last, 0.05 * loss_first);
  EXPECT_LT(after, 0.25);
  EXPECT_LT(after, 0.1 * before);
}

}  // namespace
}  // namespace tubescope
