// Calibration speed on a default simulated record (2 pairs x 15 views at 1600x1200 plus the
// world frame). The record is rendered once into $TUBESCOPE_BENCH_DIR (default
// /tmp/tubescope-bench) and reused. Run: build/tests/bench/tubescope_calibration_bench
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "acquisition/sim/simulate_record.h"
#include "calibration/record_calibration.h"

namespace tubescope {
namespace {

std::filesystem::path Record() {
  const char* env = std::getenv("TUBESCOPE_BENCH_DIR");
  const std::filesystem::path dir = env ? env : "/tmp/tubescope-bench";
  const auto record = dir / "calib15";
  if (!std::filesystem::exists(record / "frames" / "index.csv")) {
    std::filesystem::remove_all(record);
    std::filesystem::remove_all(dir / "calib15.truth");
    sim::SimConfig c = sim::Preset("default");
    c.frames = 1;
    c.views_per_pair = 15;
    sim::SimulateRecord(c, record, dir / "calib15.truth");
  }
  return record;
}

void BM_CalibrateRecord(benchmark::State& state) {
  const TestRecord record = TestRecord::Open(Record());
  for (auto _ : state) {
    CalibrationSummary run = CalibrateRecord(record);
    benchmark::DoNotOptimize(run);
    state.counters["verdict_good"] = run.verdict == Verdict::kGood;
  }
}
BENCHMARK(BM_CalibrateRecord)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace tubescope

BENCHMARK_MAIN();
