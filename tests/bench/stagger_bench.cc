// `tubescope_stagger_bench`: the learned stagger's shift error on processed records,
// per record and per way of applying the network (passes of iterative refinement x rotated
// draws averaged, learned_stagger.h), with the time an estimate takes. The records need their
// clouds (`tubescope process REC --save-clouds`) and the simulator's truth beside them
// (<record>.truth/truth.yaml), as `tubescope train-stagger` does; frames are taken as they are
// (no augmentation): their true shifts are the simulator's.
//
//   tubescope_stagger_bench --records R1 R2 ... [--model M.pt] [--iterations 1,3] [--draws 1,4]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <fmt/core.h>

#include "analysis/processing/stagger_training.h"
#include "analysis/stagger/learned_stagger.h"
#include "analysis/stagger/stagger_net.h"

namespace {

using namespace tubescope;

struct Row {
  double median = 0., worst = 0., ms = 0.;
};

Row Evaluate(const std::vector<StaggerSample>& samples, const StaggerNet& net,
             const LearnedStaggerOptions& how) {
  std::vector<double> errors;
  const auto start = std::chrono::steady_clock::now();
  for (const StaggerSample& s : samples)
    errors.push_back((PredictStaggerShift(s.cloud, net, how) - s.shift).norm());
  Row r;
  r.ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
         samples.size();
  std::sort(errors.begin(), errors.end());
  r.median = errors[errors.size() / 2];
  r.worst = errors.back();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Shift error of the learned stagger on processed records with saved clouds"};
  std::vector<std::string> records;
  std::string model;
  std::vector<int> iterations{1, 3}, draws{1, 4};
  app.add_option("--records", records, "Processed simulated records (--save-clouds)")->required();
  app.add_option("--model", model, "The model (default: the shipped one)");
  app.add_option("--iterations", iterations, "Passes of refinement to compare")->delimiter(',');
  app.add_option("--draws", draws, "Rotated draws averaged per pass to compare")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  try {
    SetTorchThreads(1);
    const auto net = StaggerNet::Load(StaggerModelPath(model));
    std::printf("%-28s %5s %5s %12s %10s %8s\n", "record", "iters", "draws", "median (mm)",
                "worst (mm)", "ms/frame");
    for (const std::string& rec : records) {
      const std::vector<StaggerSample> samples = LoadStaggerSamples(rec);
      for (int it : iterations) {
        for (int d : draws) {
          const Row r = Evaluate(samples, *net, {it, d});
          std::printf("%-28s %5d %5d %12.3f %10.3f %8.1f\n",
                      std::filesystem::path(rec).filename().string().c_str(), it, d, r.median,
                      r.worst, r.ms);
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tubescope_stagger_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
