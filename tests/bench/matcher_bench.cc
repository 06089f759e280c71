// `tubescope_matcher_bench`: the IC-GN matcher's cost per point on one core against the
// arithmetic floor measured in the same run. One camera of a simulated record: the grid of
// subsets on the tube (every --grid-px pixels where it faces the camera within 45°, as the
// fields' grid) is followed from the reference image frame by frame up to frame --frame - 1
// (the seeds), then frame --frame is timed on one thread as a test tracks it (CameraTracks::Next:
// pilots, starts from their motion, the lost found again). The floor: the same number of subset
// interpolations (IC-GN iterations x subset pixels, each a 4 x 4 cubic B-spline sum at an
// affinely warped place) done by a plain loop over the same coefficients, compiled for
// x86-64-v3 (AVX2, FMA) where the processor has it, as the matcher's sums are. Their ratio is
// what the matcher spends beyond interpolating (the correlation, the Gauss-Newton update, the
// searches, the checks). Beside it, the same frame tracked the plain way: every point from its
// own seed, searched for within 20 px where that fails.
//
//   tubescope_matcher_bench [--preset default] [--seed 1] [--frame 6] [--camera 0]
//                           [--grid-px 14] [--repeat 5]
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/core.h>

#include "acquisition/sim/material_truth.h"
#include "acquisition/sim/sim_rig.h"
#include "analysis/tracking/camera_tracks.h"
#include "core/record/test_record.h"
#include "core/util/simd.h"
#include "tests/bench/bench_record.h"

namespace {

using namespace tubescope;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr int kSearchPx = 20;  // as the fields search

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The camera's grid pixels whose subset lies on the tube where it faces the camera within 45°
// (the fields' grid).
std::vector<cv::Point> Grid(const sim::SimCamera& camera, const sim::Specimen& s, int step, int r) {
  std::vector<cv::Point> out;
  for (int y = 2 * r; y < camera.intrinsics.height - 2 * r; y += step) {
    for (int x = 2 * r; x < camera.intrinsics.width - 2 * r; x += step) {
      const auto m = sim::SeenMaterialPoint(camera, s, {x, y}, r);
      if (m && sim::FacesCamera(camera, s, m->world, m->h, 45.)) out.push_back({x, y});
    }
  }
  return out;
}

struct Work {
  cv::Point centre;
  SubsetWarp warp;
  int iterations = 0;
};

// The floor: each work item's subset interpolated `iterations` times at its warp, a plain
// cubic B-spline sum per pixel over `coeff` (CV_64F, its pixel (0, 0) at `origin` of the image),
// the sums kept so nothing is elided.
TUBESCOPE_SIMD_CLONES double FloorLoop(const cv::Mat& coeff, const cv::Point& origin,
                                       const std::vector<Work>& work, int r) {
  const int stride = static_cast<int>(coeff.step1());
  const float* base = coeff.ptr<float>(0);
  double total = 0.;
  for (const Work& w : work) {
    const double a0 = 1. + w.warp.ux, a1 = w.warp.uy, a2 = w.warp.vx, a3 = 1. + w.warp.vy;
    const double x = w.centre.x + w.warp.u - origin.x, y = w.centre.y + w.warp.v - origin.y;
    if (!(x - 2. * r > 1. && y - 2. * r > 1. && x + 2. * r < coeff.cols - 3. &&
          y + 2. * r < coeff.rows - 3.)) {
      continue;  // left the prepared part (a lost point): as the matcher, not sampled
    }
    for (int it = 0; it < w.iterations; ++it) {
      double sum = 0.;
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const double px = x + a0 * dx + a1 * dy + 1e-9 * it, py = y + a2 * dx + a3 * dy;
          const int ix = static_cast<int>(px), iy = static_cast<int>(py);
          const double tx = px - ix, ty = py - iy, sx = 1. - tx, sy = 1. - ty;
          const double wx[4] = {sx * sx * sx, (3. * tx - 6.) * tx * tx + 4.,
                                ((-3. * tx + 3.) * tx + 3.) * tx + 1., tx * tx * tx};
          const double wy[4] = {sy * sy * sy, (3. * ty - 6.) * ty * ty + 4.,
                                ((-3. * ty + 3.) * ty + 3.) * ty + 1., ty * ty * ty};
          const float* c = base + (iy - 1) * stride + ix - 1;
          double v = 0.;
          for (int j = 0; j < 4; ++j, c += stride) {
            v += wy[j] * (wx[0] * c[0] + wx[1] * c[1] + wx[2] * c[2] + wx[3] * c[3]);
          }
          sum += v;
        }
      }
      total += sum * (1. / 36.);
    }
  }
  return total;
}

cv::Mat Image(const TestRecord& record, int frame, const std::string& camera) {
  cv::Mat m = cv::imread(record.frame_image(frame, camera).string(), cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error("cannot read frame " + std::to_string(frame));
  return m;
}

struct Timed {
  double prepare_s = 1e9, next_s = 1e9, plain_s = 1e9, floor_s = 1e9, sink = 0.;
  int plain_tracked = 0;
  CameraTrackFrame result;
};

// The fastest of `repeat` runs of: the image prepared, the frame tracked by a copy of `tracks`
// (CameraTracks::Next), the plain way, and the floor over the iterations the frame took.
Timed TimeFrame(const ReferenceSubsets& reference, const CameraTracks& tracks, const cv::Mat& image,
                const std::vector<cv::Point>& centres, int frame, int repeat) {
  const int r = reference.options().subset_radius;
  Timed m;
  std::vector<Work> work;
  for (int k = 0; k < repeat; ++k) {
    auto t = Clock::now();
    const SubsetTracker tracker(reference, image, true, tracks.Region());
    m.prepare_s = std::min(m.prepare_s, Since(t));
    CameraTracks trial = tracks;
    t = Clock::now();
    m.result = trial.Next(frame, image);
    m.next_s = std::min(m.next_s, Since(t));
    if (k == 0) {
      for (std::size_t i = 0; i < centres.size(); ++i) {
        const TrackedPoint& p = m.result.points[i];
        if (p.iterations > 0) work.push_back({centres[i], p.warp, p.iterations});
      }
    }
    // The plain way, for comparison: every point from its own seed, searched where that fails.
    t = Clock::now();
    int plain_followed = 0;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      plain_followed += tracker.Track(i, tracks.seeds()[i], kSearchPx).ok();
    }
    m.plain_s = std::min(m.plain_s, Since(t) + m.prepare_s);
    m.plain_tracked = plain_followed;
    t = Clock::now();
    m.sink += FloorLoop(tracker.coefficients(), tracker.origin(), work, r);
    m.floor_s = std::min(m.floor_s, Since(t));
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The IC-GN matcher's cost per point on one core against its arithmetic floor"};
  std::string preset = "default", dir;
  std::uint64_t seed = 1;
  int frame = 6, camera = 0, grid_px = 14, repeat = 5;
  app.add_option("--preset", preset, "Simulator preset")->capture_default_str();
  app.add_option("--seed", seed, "Preset seed")->capture_default_str();
  app.add_option("--frame", frame, "The frame timed (>= 2)")->capture_default_str();
  app.add_option("--camera", camera, "Camera index")->capture_default_str();
  app.add_option("--grid-px", grid_px, "Grid step (px)")->capture_default_str();
  app.add_option("--repeat", repeat, "Timed runs (the fastest is kept)")->capture_default_str();
  app.add_option("--dir", dir, "Where the record is rendered once (default under /tmp)");
  CLI11_PARSE(app, argc, argv);
  try {
    const sim::SimConfig config = sim::Preset(preset, seed, 0);
    if (frame < 2 || frame >= config.frames) throw std::runtime_error("--frame out of range");
    if (dir.empty())
      dir = fmt::format("/tmp/tubescope-bench/tracking-{}-{}-{}", preset, seed, config.frames);
    bench::RenderOnce(config, dir);
    const TestRecord record = TestRecord::Open(fs::path(dir) / "record");
    const sim::SimRig rig(config);
    const sim::SimCamera& cam = rig.cameras().at(camera);
    const TrackOptions options;
    const int r = options.subset_radius, n = (2 * r + 1) * (2 * r + 1);
    const std::vector<cv::Point> centres = Grid(cam, rig.SpecimenAt(0), grid_px, r);
    auto t = Clock::now();
    const ReferenceSubsets reference(Image(record, 0, cam.id), centres, options);
    const double reference_s = Since(t);
    // The seeds: the points followed frame by frame up to the one before, as a test does.
    CameraTracks tracks(Image(record, 0, cam.id), centres, options);
    for (int f = 1; f < frame; ++f) tracks.Next(f, Image(record, f, cam.id));
    const cv::Mat image = Image(record, frame, cam.id);
    cv::setNumThreads(1);  // one core
    const Timed m = TimeFrame(reference, tracks, image, centres, frame, repeat);
    const CameraTrackFrame& result = m.result;
    const double match_s = m.next_s - m.prepare_s;
    const double interpolations = static_cast<double>(result.iterations) * n;
    std::printf("%s seed %llu, camera %s, frame %d from frame %d's seeds; instruction set %s\n",
                preset.c_str(), static_cast<unsigned long long>(seed), cam.id.c_str(), frame,
                frame - 1, SimdLevel());
    std::printf("%-34s %12s\n", "quantity", "value");
    std::printf("%-34s %12zu\n", "subsets", centres.size());
    std::printf("%-34s %12d\n", "followed", result.tracked);
    std::printf("%-34s %12d\n", "  started from their neighbours", result.from_neighbours);
    std::printf("%-34s %12d\n", "  searched for", result.searched);
    std::printf("%-34s %12.2f\n", "IC-GN iterations per subset",
                static_cast<double>(result.iterations) / centres.size());
    std::printf("%-34s %12.4f\n", "reference subsets s", reference_s);
    std::printf("%-34s %12.4f\n", "image prepared s (filter, spline)", m.prepare_s);
    std::printf("%-34s %12.4f\n", "frame s (one core)", m.next_s);
    std::printf("%-34s %12.4f\n", "  matching s", match_s);
    std::printf("%-34s %12.4f  (%d followed; %.2fx the time)\n",
                "  each from its seed, else searched", m.plain_s, m.plain_tracked,
                m.plain_s / m.next_s);
    std::printf("%-34s %12.0f\n", "points per second per core", centres.size() / match_s);
    std::printf("%-34s %12.1f\n", "interpolations per s (M)", 1e-6 * interpolations / match_s);
    std::printf("%-34s %12.1f\n", "floor interpolations per s (M)",
                1e-6 * interpolations / m.floor_s);
    std::printf("%-34s %12.2f  (matching / floor)\n", "ratio to the floor", match_s / m.floor_s);
    if (m.sink == 12345.) std::printf(" \n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tubescope_matcher_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
