// Simulator throughput: ray grid set-up, rendering a calibration view and a frame (Mpixel/s
// of output pixels), and PNG encoding. Run: build/tests/bench/tubescope_sim_bench
#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include "acquisition/sim/render.h"
#include "acquisition/sim/sim_rig.h"

namespace tubescope::sim {
namespace {

const SimRig& Rig() {
  static SimRig* rig = new SimRig(Preset("default"));
  return *rig;
}
const RayGrid& Grid() {
  static RayGrid* grid = new RayGrid(Rig().cameras()[0].intrinsics, 2);
  return *grid;
}

void SetPixels(benchmark::State& state, const Intrinsics& in) {
  const double mp = in.width * in.height * 1e-6;
  state.counters["Mpixel/s"] =
      benchmark::Counter(mp * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_RayGrid(benchmark::State& state) {
  for (auto _ : state) {
    RayGrid grid(Rig().cameras()[0].intrinsics, 2);
    benchmark::DoNotOptimize(grid);
  }
  SetPixels(state, Rig().cameras()[0].intrinsics);
}
BENCHMARK(BM_RayGrid)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderCalibrationView(benchmark::State& state) {
  const Scene scene = Rig().CalibrationScene(Rig().StereoTargets(0)[4]);
  for (auto _ : state) {
    cv::Mat img = Render(scene, Rig().cameras()[0], Grid(), RenderOptions{});
    benchmark::DoNotOptimize(img.data);
  }
  SetPixels(state, Rig().cameras()[0].intrinsics);
}
BENCHMARK(BM_RenderCalibrationView)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderFrame(benchmark::State& state) {
  const Scene scene = Rig().FrameScene(11);
  for (auto _ : state) {
    cv::Mat img = Render(scene, Rig().cameras()[0], Grid(), RenderOptions{});
    benchmark::DoNotOptimize(img.data);
  }
  SetPixels(state, Rig().cameras()[0].intrinsics);
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same frame with sections that translate only (no bending rotation): the cost of the
// bending kinematics, in the same run.
void BM_RenderFrameStraightSections(benchmark::State& state) {
  SimConfig c = Preset("default");
  c.rotate_sections = false;
  const SimRig rig(c);
  const Scene scene = rig.FrameScene(11);
  for (auto _ : state) {
    cv::Mat img = Render(scene, rig.cameras()[0], Grid(), RenderOptions{});
    benchmark::DoNotOptimize(img.data);
  }
  SetPixels(state, rig.cameras()[0].intrinsics);
}
BENCHMARK(BM_RenderFrameStraightSections)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  const cv::Mat img = Render(Rig().FrameScene(0), Rig().cameras()[0], Grid(), RenderOptions{});
  std::vector<unsigned char> buf;
  for (auto _ : state) {
    cv::imencode(".png", img, buf, {cv::IMWRITE_PNG_COMPRESSION, 3});
    benchmark::DoNotOptimize(buf.data());
  }
  SetPixels(state, Rig().cameras()[0].intrinsics);
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace tubescope::sim

BENCHMARK_MAIN();
