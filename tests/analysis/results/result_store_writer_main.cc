// Test helper: a writer process that processes every pending frame of a database, one
// transaction per frame, slowly enough to be killed in the middle of a run.
// Usage: result_store_writer DB FRAMES MEASUREMENTS_PER_FRAME SLEEP_MS
// Prints the number of frames it committed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "analysis/results/result_store.h"
#include "core/database/run_store.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: result_store_writer DB FRAMES MEASUREMENTS SLEEP_MS\n");
    return 2;
  }
  using namespace tubescope;
  const int frames = std::atoi(argv[2]);
  const int per_frame = std::atoi(argv[3]);
  const int sleep_ms = std::atoi(argv[4]);
  auto db = Database::Open(argv[1]);
  RunStore store(*db);
  ResultStore results(*db);
  std::vector<std::pair<int, double>> all;
  for (int f = 0; f < frames; ++f) all.emplace_back(f, 60. * f);
  store.RegisterFrames(all);
  const auto run = store.BeginRun({"result_store_writer", "test", "{}"});
  int committed = 0;
  for (int f : store.FramesWithStatus(FrameStatus::kPending)) {
    FrameRows r;
    r.frame = f;
    r.run_id = run;
    for (int i = 0; i < per_frame; ++i) {
      r.measurements.push_back({f, 1. + i, 200. + f + 0.001 * i,
                                i % 2 ? Method::kCorrected : Method::kUncorrected, Estimator::kMesh,
                                0.1});
    }
    r.artifacts.push_back(
        {"mesh", "meshes/" + std::to_string(f) + ".ply", per_frame, 2 * per_frame});
    r.timings.push_back({"write", 0.001});
    results.CommitFrame(r);
    ++committed;
    std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
  }
  store.FinishRun(run, RunStatus::kFinished);
  std::printf("%d\n", committed);
  return 0;
}
