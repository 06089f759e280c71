// Registration benches in the form of seed 001's tables (a table printer, not a unit test):
//   --table flavours  ICP flavours on a textured box from random starts (paper Table 1: not
//                     converged / bad convergence / success / mean iterations), with timing;
//   --table angles    success rate by initial rotation 10..50 degrees on a real piping design
//                     (the Revit FVF line), per geometric flavour, with timing (seed 001's Table
//                     2);
//   --table loop      LUM vs ELCH on a loop of views with injected translation or rotation
//                     noise (paper Table 2: error after refinement).
// Run: build/tests/bench/tubescope_registration_bench [--table all] [--trials N]
#include <CLI/CLI.hpp>

#include <Eigen/Geometry>

#include <cstdio>
#include <random>
#include <string>

#include "core/record/pose.h"
#include "registration/icp.h"
#include "registration/multiview.h"
#include "registration/solid_model.h"
#include "tests/registration/registration_scenes.h"

namespace {
using namespace tubescope;

struct Tally {
  int not_converged = 0, bad = 0, success = 0, iterations = 0;
  double seconds = 0.;
  void Add(const IcpResult& r, double angle_err, double mm_err, double max_deg, double max_mm) {
    iterations += r.iterations;
    seconds += r.seconds;
    if (!r.ok) {
      ++not_converged;
    } else if (angle_err > max_deg || mm_err > max_mm) {
      ++bad;
    } else {
      ++success;
    }
  }
};

void Flavours(const Solid& solid, int trials, double max_angle, unsigned seed) {
  // A printed box (the paper's Lipton box) or a labelled can, seen from above (the bottom
  // hidden), 0.5 mm noise, random starts.
  std::mt19937 rng(seed);
  const testing::TexturedCloud design = testing::TexturedSolid(solid, 2., 0., 0., rng);
  const float bottom = solid.kind == Solid::Kind::kBox
                           ? static_cast<float>(-solid.box_size_mm.z() / 2. + 1.)
                           : static_cast<float>(-solid.height_mm / 2. + 1.);
  const int up = solid.kind == Solid::Kind::kBox ? 2 : 1;  // the axis pointing up
  std::printf(
      "\nICP flavours, textured %s, %d random starts (rotation U(0, %.0f) deg, "
      "translation U(0, 30) mm), scan 0.5 mm noise, bottom hidden;\n"
      "success = error < 1 deg and < 2 mm\n\n",
      ToString(solid).c_str(), trials, max_angle);
  std::printf(
      "| flavour | not converged [%%] | bad convergence [%%] | success [%%] | mean "
      "iterations | mean time [s] |\n|---|---|---|---|---|---|\n");
  std::vector<std::pair<Eigen::Isometry3d, testing::TexturedCloud>> cases;
  std::uniform_real_distribution<double> u(0., 1.);
  for (int t = 0; t < trials; ++t) {
    testing::TexturedCloud scan = testing::TexturedSolid(solid, 2.3, 0.5, 0.02, rng);
    testing::TexturedCloud seen;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      if (scan.points[i][up] < bottom) continue;
      seen.points.push_back(scan.points[i]);
      seen.colours.push_back(scan.colours[i]);
    }
    const Eigen::Isometry3d T = testing::RandomMotion(max_angle * u(rng), 30. * u(rng), rng);
    seen.points = Transformed(seen.points, T);
    cases.emplace_back(T, std::move(seen));
  }
  for (IcpFlavour f : AllIcpFlavours()) {
    Tally tally;
    for (const auto& [T, scan] : cases) {
      IcpOptions o;
      o.flavour = f;
      o.max_correspondence_mm = 40.;
      o.max_iterations = 50;
      o.downsample_mm = 4.;
      o.transformation_epsilon = 1e-8;
      const IcpResult r = AlignIcp(scan.points, design.points, Eigen::Isometry3d::Identity(), o,
                                   scan.colours, design.colours);
      double da = 0., dt = 0.;
      {
        const PoseDelta delta = PoseDifference(T.inverse(), r.T_design_scan);
        da = delta.degrees;
        dt = delta.millimetres;
      }
      tally.Add(r, da, dt, 1., 2.);
    }
    const double n = trials / 100.;
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f | %.2f |\n", ToString(f).c_str(),
                tally.not_converged / n, tally.bad / n, tally.success / n,
                static_cast<double>(tally.iterations) / trials, tally.seconds / trials);
    std::fflush(stdout);
  }
}

void Angles(int trials, unsigned seed) {
  std::mt19937 rng(seed);
  const Cloud design = testing::PipingDesign(1000, 15.);
  std::printf(
      "\nSuccess rate by initial rotation, Revit FVF line (all 97 components, %zu "
      "points), scan: 20 %% removed, 0.5 mm noise, translation 50 mm; %d random axes "
      "per angle; success = error < 0.1 deg and < 0.5 mm\n\n",
      design.size(), trials);
  std::printf(
      "| flavour | 10 deg | 20 deg | 30 deg | 40 deg | 50 deg | mean time [s] |\n"
      "|---|---|---|---|---|---|---|\n");
  const double angles[] = {10., 20., 30., 40., 50.};
  std::vector<std::vector<std::pair<Eigen::Isometry3d, Cloud>>> cases(5);
  for (int a = 0; a < 5; ++a) {
    for (int t = 0; t < trials; ++t) {
      const Eigen::Isometry3d T = testing::RandomMotion(angles[a], 50., rng);
      cases[a].emplace_back(T, testing::Occluded(design, T, 0.2, 0.5, rng));
    }
  }
  for (IcpFlavour f :
       {IcpFlavour::kPointToPoint, IcpFlavour::kPointToPlane, IcpFlavour::kGeneralized}) {
    std::printf("| %s |", ToString(f).c_str());
    double seconds = 0.;
    for (int a = 0; a < 5; ++a) {
      int ok = 0;
      for (const auto& [T, scan] : cases[a]) {
        IcpOptions o;
        o.flavour = f;
        o.max_correspondence_mm = 300.;
        o.max_iterations = 100;
        o.downsample_mm = 12.;
        o.transformation_epsilon = 1e-8;
        const IcpResult r = AlignIcp(scan, design, Eigen::Isometry3d::Identity(), o);
        double da = 0., dt = 0.;
        {
          const PoseDelta delta = PoseDifference(T.inverse(), r.T_design_scan);
          da = delta.degrees;
          dt = delta.millimetres;
        }
        ok += r.ok && da < 0.1 && dt < 0.5;
        seconds += r.seconds;
      }
      std::printf(" %.0f %% |", 100. * ok / trials);
      std::fflush(stdout);
    }
    std::printf(" %.2f |\n", seconds / (5. * trials));
  }
}

void Loop(unsigned seed) {
  std::printf(
      "\nLoop closure, 8 views of a box around it, 150 ideal feature matches per "
      "neighbouring pair (0.3 mm noise per view), noise injected into views 1..7 "
      "about the object; mean error of views 1..7 after refinement\n\n");
  std::printf(
      "| input | LUM [mm] | LUM [deg] | ELCH [mm] | ELCH [deg] | LUM time [s] |\n"
      "|---|---|---|---|---|---|\n");
  struct Row {
    double mm, deg;
  };
  for (const Row& row : {Row{0., 0.}, Row{5., 0.}, Row{10., 0.}, Row{50., 0.}, Row{100., 0.},
                         Row{0., 5.}, Row{0., 10.}, Row{0., 30.}, Row{0., 60.}, Row{0., 90.}}) {
    testing::LoopSceneOptions o;
    o.views = 8;
    o.noise_translation_mm = row.mm;
    o.noise_angle_deg = row.deg;
    o.seed = seed;
    const testing::LoopScene scene = testing::MakeLoopScene(o);
    double la = 0., lt = 0., ea = 0., et = 0.;
    const LoopResult lum = RefineViews(scene.views, {LoopMethod::kLum, 50, 1e-7});
    testing::LoopError(lum.T_global_view, scene.truth, &la, &lt);
    const LoopResult elch = RefineViews(scene.views, {LoopMethod::kElch});
    testing::LoopError(elch.T_global_view, scene.truth, &ea, &et);
    std::printf("| %s | %.2f | %.2f | %.2f | %.2f | %.3f |\n",
                row.deg > 0. ? (std::to_string(static_cast<int>(row.deg)) + " deg").c_str()
                             : (std::to_string(static_cast<int>(row.mm)) + " mm").c_str(),
                lt, la, et, ea, lum.seconds);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Registration benches (tables like seed 001's)");
  std::string table = "all";
  int trials = 20;
  unsigned seed = 1;
  double max_angle = 45.;
  app.add_option("--max-angle", max_angle, "Flavours table: largest initial rotation (deg)");
  app.add_option("--table", table, "flavours, angles, loop or all")
      ->check(CLI::IsMember({"flavours", "angles", "loop", "all"}));
  app.add_option("--trials", trials, "Random starts per flavour / per angle");
  app.add_option("--seed", seed, "Random seed");
  CLI11_PARSE(app, argc, argv);
  if (table == "flavours" || table == "all") {
    Flavours(ParseSolid("box:150,100,60"), trials, max_angle, seed);
    Flavours(ParseSolid("cylinder:100,120"), trials, max_angle, seed);
  }
  if (table == "angles" || table == "all") Angles(trials, seed);
  if (table == "loop" || table == "all") Loop(seed);
  return 0;
}
