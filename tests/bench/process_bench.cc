// `tubescope_process_bench`: accuracy and speed of processing on a simulated record, end to
// end (images on disk -> measurements in SQLite), printed as tables to compare run to run.
//
//   tubescope_process_bench [--preset default] [--frames N] [--calibration calibrated|true]
//                           [--jobs N] [--dir DIR] [--check]
//
// The record is rendered once into DIR (default /tmp/tubescope-bench/<preset>-<frames>) and
// reused; it is calibrated with `tubescope calibrate`'s code (or given the simulator's exact
// calibration) and processed from scratch each run. With --check the exit status says whether
// the accuracy bars hold: corrected mesh diameters MAE <= 0.3 mm and max <= 1.0 mm against the
// truth at every section and frame; on a record with a shift, corrected MAE at least 5x below
// uncorrected and the estimated shift within 0.3 mm of the truth on every shifted frame.
#include <sys/resource.h>

#include <CLI/CLI.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <map>

#include <fmt/core.h>

#include "acquisition/sim/sim_rig.h"
#include "analysis/monitoring/metrics.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/result_store.h"
#include "app/mode_option.h"
#include "core/database/run_store.h"
#include "core/util/memory.h"
#include "core/util/version.h"
#include "reports/csv_export.h"
#include "tests/bench/bench_record.h"

namespace fs = std::filesystem;
using namespace tubescope;

// The reference cost of a frame: SGBM alone (3-way, the pipeline's block size and disparity
// range) on both pairs' full rectified images, one thread per pair, images already in memory.
// Mean wall seconds over the frames.
double SgbmOnlySeconds(const TestRecord& record, int frames, int block) {
  const PreparedCalibration prepared(Calibration::Load(record.calibration_yaml_path()),
                                     record.rig(), /*float_maps=*/false);  // SGBM's maps only
  const Calibration& cal = prepared.calibration();
  double total = 0.;
  int n = 0;
  for (const FrameEntry& e : record.Frames()) {
    if (n == frames) break;
    std::map<std::string, cv::Mat> img;
    for (const auto& [cam, file] : e.images)
      img[cam] = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::future<void>> work;
    for (const StereoPair& p : record.rig().pairs) {
      work.push_back(std::async(std::launch::async, [&, p] {
        const PairCalibration& pc = *cal.Pair(p.id);
        const RectifyMaps& m = prepared.maps(p.id);
        int min_d = 0, num_d = 16;
        RoiDisparityRange(*cal.Camera(pc.left), pc, record.rig().specimen.roi_world, 8., &min_d,
                          &num_d);
        cv::Mat rl, rr, disp;
        cv::remap(img.at(pc.left), rl, m.left_x, m.left_y, cv::INTER_LINEAR);
        cv::remap(img.at(pc.right), rr, m.right_x, m.right_y, cv::INTER_LINEAR);
        auto sgbm =
            cv::StereoSGBM::create(min_d, num_d, block, 8 * block * block, 32 * block * block, 1, 0,
                                   10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
        sgbm->compute(rl, rr, disp);
      }));
    }
    for (auto& w : work) w.get();
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++n;
  }
  return total / std::max(1, n);
}

// Each stored estimate's error against the truth, per method (median, worst, time).
void PrintEstimateErrors(const std::vector<std::pair<int, StaggerEstimateRow>>& estimates,
                         const sim::SimRig& rig) {
  std::map<std::string, std::vector<double>> errors, seconds;
  const std::string moved = rig.rig().cameras[rig.rig().pairs[1].left].id;
  for (const auto& [frame, e] : estimates) {
    const Eigen::Vector3d t = rig.ShiftAt(frame, moved);
    errors[e.method].push_back(std::hypot(e.px_mm - t.x(), e.pz_mm - t.z()));
    seconds[e.method].push_back(e.seconds);
  }
  if (errors.empty()) return;
  std::printf("\n%-10s %7s %12s %12s %12s\n", "estimate", "frames", "median mm", "worst mm",
              "mean s");
  for (auto& [method, v] : errors) {
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    double mean_s = 0.;
    for (double x : seconds[method]) mean_s += x / seconds[method].size();
    std::printf("%-10s %7zu %12.3f %12.3f %12.4f\n", method.c_str(), v.size(),
                sorted[sorted.size() / 2], sorted.back(), mean_s);
  }
}

// The bench's options: the record, the calibration and every processing setting it compares.
struct BenchArgs {
  std::string preset = "default", calibration = "calibrated", dir;
  int frames = 0, jobs = 1;
  std::uint64_t seed = 1;
  bool check = false, sgbm_full = false, return_memory = false;
  int block_size = 3;
  double smooth_radius = 0.;
  int max_frames = -1;
  Mesher mesher = PipelineOptions{}.mesher;
  OutlierTest outlier = FilterOptions{}.outlier;
  int stagger_points = 0, cylinder_points = 0;
  StereoOptions stereo;
  StaggerOptions stagger;
  std::string stagger_model;
  StaggerMode stagger_method = PipelineOptions{}.stagger_method;
  FitWeights fit_weights = PipelineOptions{}.fit_weights;
  int uncertainty_samples = UncertaintyOptions{}.samples;
  int uncertainty_draw_stride = UncertaintyOptions{}.draw_stride;
};

void AddRecordOptions(CLI::App& cli, BenchArgs& a) {
  cli.add_option("--preset", a.preset, "Simulator preset")->capture_default_str();
  cli.add_option("--frames", a.frames, "Frames to simulate (0 = the preset's)");
  cli.add_option("--seed", a.seed, "Simulator seed (preset drawn: the rig's draw)")
      ->capture_default_str();
  cli.add_option("--calibration", a.calibration, "calibrated (from the record's views) or true")
      ->check(CLI::IsMember({"calibrated", "true"}))
      ->capture_default_str();
  cli.add_option("--jobs", a.jobs, "Frames at once")->capture_default_str();
  cli.add_option("--dir", a.dir, "Where the record is kept between runs");
  cli.add_flag("--check", a.check, "Exit 1 when a bar of the accuracy target is not met");
  cli.add_option("--process-frames", a.max_frames, "Process only frames 0..N-1 of the record");
  cli.add_option("--uncertainty-samples", a.uncertainty_samples,
                 "Calibration draws per frame for the sigmas (0 = none)")
      ->capture_default_str();
  cli.add_option("--uncertainty-draw-stride", a.uncertainty_draw_stride,
                 "Every Nth point of each pair's cloud moved by the draws")
      ->capture_default_str();
  cli.add_flag("--return-memory", a.return_memory,
               "Let freed memory go back to the kernel (glibc's default; tubescope keeps it)");
}

void AddStageOptions(CLI::App& cli, BenchArgs& a) {
  cli.add_option("--block-size", a.block_size, "SGBM block size")->capture_default_str();
  cli.add_flag("--sgbm-full", a.sgbm_full, "MODE_SGBM (8 paths) instead of 3-way");
  cli.add_option("--smooth-radius", a.smooth_radius, "MLS smoothing radius (mm, 0 = off)");
  app::AddModeOption(cli, "--mesher", a.mesher, "height_field or poisson");
  app::AddModeOption(cli, "--outlier", a.outlier, "Outlier test: grid, sor or none");
  cli.add_option("--stagger-points", a.stagger_points,
                 "Stagger: points per pair and slice (0 = default)");
  cli.add_option("--cylinder-points", a.cylinder_points, "Cylinder fit subsample (0 = default)");
  cli.add_option("--stagger-slices", a.stagger.slices, "Stagger: slices")->capture_default_str();
  cli.add_option("--stagger-thickness", a.stagger.thickness_mm, "Stagger: slab thickness (mm)")
      ->capture_default_str();
  cli.add_option("--stagger-arc", a.stagger.max_arc_angle_deg,
                 "Stagger: largest angle from each arc's middle (deg)")
      ->capture_default_str();
  cli.add_option("--stagger-to", a.stagger.to_height_mm, "Stagger: top of the band (mm)")
      ->capture_default_str();
  cli.add_option("--stagger-oval", a.stagger.ovalization, "Stagger: the ovalization term (1/0)")
      ->capture_default_str();
  app::AddModeOption(cli, "--fit-weights", a.fit_weights,
                     "Sigma weights in: fits (cylinder and section circles), stagger, all or none");
  app::AddModeOption(cli, "--stagger", a.stagger_method,
                     "geometric, learned or both (both: both estimates' errors are tabled)");
  cli.add_option("--stagger-model", a.stagger_model, "learned: model file (default: models/)");
}

void AddDicOptions(CLI::App& cli, StereoOptions& stereo) {
  app::AddModeOption(cli, "--matcher", stereo.matcher, "sgbm or dic");
  cli.add_option("--dic-step", stereo.dic_step_px, "dic: grid step (px; 0 = from --dic-spacing)")
      ->capture_default_str();
  cli.add_option("--dic-spacing", stereo.dic_spacing_mm, "dic: grid spacing on the surface (mm)")
      ->capture_default_str();
  cli.add_option("--coarse-scale", stereo.coarse_scale, "dic: SGBM start downscaled by 1 or 2")
      ->capture_default_str();
  cli.add_option("--subset-radius", stereo.dic.subset_radius, "dic: subset radius (px)")
      ->capture_default_str();
  cli.add_option("--shape-order", stereo.dic.shape_order,
                 "dic: shape function order (1: affine + curvature correction, 2: second order)")
      ->capture_default_str();
  cli.add_option("--dic-tolerance", stereo.dic.tolerance, "dic: IC-GN stop (px)")
      ->capture_default_str();
  cli.add_option("--max-jump", stereo.dic.max_neighbour_jump_px,
                 "dic: largest coarse disparity jump inside a subset (px)")
      ->capture_default_str();
  app::AddModeOption(cli, "--dic-images", stereo.dic_images,
                     "dic: match in the rectified or the raw images");
  app::AddModeOption(cli, "--curvature-response", stereo.curvature_response,
                     "dic: the curvature bias's model, subset or uniform");
  cli.add_option("--curvature-correction", stereo.curvature_correction,
                 "dic: remove the affine subset's curvature bias (1/0)")
      ->capture_default_str();
}

ProcessOptions ProcessOptionsOf(const BenchArgs& a) {
  ProcessOptions po;
  po.jobs = a.jobs;
  po.pipeline.stereo = a.stereo;
  po.pipeline.uncertainty.samples = a.uncertainty_samples;
  po.pipeline.uncertainty.draw_stride = a.uncertainty_draw_stride;
  po.pipeline.stereo.block_size = a.block_size;
  po.pipeline.stereo.three_way = !a.sgbm_full;
  po.pipeline.filter.smooth_radius_mm = a.smooth_radius;
  po.pipeline.mesher = a.mesher;
  po.pipeline.filter.outlier = a.outlier;
  po.pipeline.stagger = a.stagger;
  if (a.stagger_points > 0) po.pipeline.stagger.max_points_per_pair = a.stagger_points;
  po.pipeline.stagger_method = a.stagger_method;
  po.pipeline.fit_weights = a.fit_weights;
  po.pipeline.stagger_model = a.stagger_model;
  if (a.cylinder_points > 0)
    po.pipeline.cylinder.max_points = static_cast<std::size_t>(a.cylinder_points);
  if (a.max_frames > 0) po.last_frame = a.max_frames - 1;
  return po;
}

// The speed table: each stage's mean, wall time and throughput, the latency against SGBM alone
// (measured before and after processing and averaged: this machine's speed drifts by 10-30 %
// over a minute), peak RSS, the failed frames.
void PrintSpeed(const BenchArgs& a, const ProcessSummary& s, double sgbm_before,
                double sgbm_after) {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("\n== speed (%s, %d frames, jobs %d) ==\n", a.preset.c_str(), s.processed, a.jobs);
  std::printf("%-24s %9s\n", "stage", "mean s");
  for (const StageTiming& t : s.mean_timings)
    std::printf("%-24s %9.3f\n", t.stage.c_str(), t.seconds);
  const double wall = s.seconds / std::max(1, s.processed);
  std::printf("%-24s %9.3f\n", "wall per frame", wall);
  std::printf("%-24s %9.2f\n", "frames per second", 1. / wall);
  double latency = 0.;
  for (const StageTiming& t : s.mean_timings) {
    if (t.stage == "frame_total") latency = t.seconds;
  }
  const double sgbm = 0.5 * (sgbm_before + sgbm_after);
  std::printf("%-24s %9.3f  (before %.3f, after processing %.3f)\n", "SGBM only (both pairs)", sgbm,
              sgbm_before, sgbm_after);
  std::printf("%-24s %9.2f  (frame_total / SGBM only; bar <= 1.3 at --jobs 1)\n", "latency ratio",
              latency / sgbm);
  std::printf("%-24s %9.0f MiB\n", "peak RSS", usage.ru_maxrss / 1024.);
  for (const auto& [frame, reason] : s.failures)
    std::printf("FAILED frame %d: %s\n", frame, reason.c_str());
}

// Each frame's stagger (pair B, the one the simulator moves) against the truth; the worst error
// over the shifted frames and over every frame.
struct ShiftErrors {
  double worst_shifted = 0., worst_any = 0.;
  bool any_shift = false;
};

ShiftErrors PrintShiftErrors(Database& store, const sim::SimRig& rig) {
  ShiftErrors e;
  std::printf("\n%-6s %18s %18s %9s\n", "frame", "true shift x,z", "estimated x,z", "error");
  for (const FrameRow& f : RunStore(store).Frames()) {
    const auto staggers = ResultStore(store).FrameStagger(f.frame);
    if (staggers.empty()) continue;
    const Stagger* st = &staggers.front();
    const Eigen::Vector3d t = rig.ShiftAt(f.frame, rig.rig().cameras[rig.rig().pairs[1].left].id);
    const double err = std::hypot(st->px_mm - t.x(), st->pz_mm - t.z());
    e.worst_any = std::max(e.worst_any, err);
    if (t.norm() > 0) {
      e.any_shift = true;
      e.worst_shifted = std::max(e.worst_shifted, err);
    }
    std::printf("%-6d %8.3f,%8.3f  %8.3f,%8.3f  %9.3f\n", f.frame, t.x(), t.z(), st->px_mm,
                st->pz_mm, err);
  }
  return e;
}

// The accuracy bars (corrected mesh MAE <= 0.3 mm, max <= 1.0 mm, >= 5x below uncorrected,
// worst shift error <= 0.3 mm on the shifted frames; every frame's <= 0.15 mm is printed
// beside); whether they are met.
bool PrintBars(const std::vector<SectionMetrics>& pooled, const ProcessSummary& s,
               const ShiftErrors& e) {
  bool ok = s.failures.empty();
  double mae_c = -1, max_c = -1, mae_u = -1;
  for (const SectionMetrics& m : pooled) {
    if (m.method == Method::kCorrected && m.estimator == Estimator::kMesh) {
      mae_c = m.mae_mm;
      max_c = m.max_abs_mm;
    }
    if (m.method == Method::kUncorrected && m.estimator == Estimator::kFit) mae_u = m.mae_mm;
  }
  std::printf("\nbars: corrected MAE %.3f (<= 0.3) %s, max %.3f (<= 1.0) %s", mae_c,
              mae_c <= 0.3 ? "met" : "NOT MET", max_c, max_c <= 1.0 ? "met" : "NOT MET");
  ok = ok && mae_c >= 0 && mae_c <= 0.3 && max_c <= 1.0;
  if (e.any_shift) {
    const bool ratio = mae_u >= 5. * mae_c;
    std::printf(", uncorrected/corrected MAE %.1fx (>= 5) %s, worst shift error %.3f (<= 0.3) %s",
                mae_u / mae_c, ratio ? "met" : "NOT MET", e.worst_shifted,
                e.worst_shifted <= 0.3 ? "met" : "NOT MET");
    ok = ok && ratio && e.worst_shifted <= 0.3;
  }
  // Every frame counts here, the unshifted ones too (their error is the calibration's and the
  // matching's alone).
  std::printf("\nworst shift error over every frame %.3f mm (<= 0.15) %s\n", e.worst_any,
              e.worst_any <= 0.15 ? "met" : "NOT MET");
  return ok;
}

int main(int argc, char** argv) {
  CLI::App cli{"Accuracy and speed of `tubescope process` on a simulated record"};
  BenchArgs a;
  AddRecordOptions(cli, a);
  AddStageOptions(cli, a);
  AddDicOptions(cli, a.stereo);
  CLI11_PARSE(cli, argc, argv);
  if (!a.return_memory) KeepFreedMemoryForReuse();  // as the tubescope command does
  const sim::SimConfig config = sim::Preset(a.preset, a.seed, a.frames);
  const std::string dir =
      !a.dir.empty() ? a.dir
      : a.seed == 1
          ? fmt::format("/tmp/tubescope-bench/{}-{}", a.preset, config.frames)
          : fmt::format("/tmp/tubescope-bench/{}-{}-s{}", a.preset, config.frames, a.seed);
  const fs::path record_dir = fs::path(dir) / "record", truth_dir = fs::path(dir) / "truth";
  bench::RenderOnce(config, dir);
  const fs::path results = fs::path(dir) / ("results-" + a.calibration);
  fs::remove_all(results);
  const TestRecord record = TestRecord::Open(record_dir, results);
  record.PrepareResults();
  auto store = Database::Open(record.database_path());
  bench::CalibrateForBench(record, *store, a.calibration, truth_dir);
  const ProcessOptions po = ProcessOptionsOf(a);
  const int reference_frames = std::max(1, std::min(static_cast<int>(record.Frames().size()), 4));
  const double sgbm_before = SgbmOnlySeconds(record, reference_frames, a.block_size);
  const auto run_id = RunStore(*store).BeginRun({"process", SoftwareVersion(), OptionsJson(po)});
  const ProcessSummary s = ProcessRecord(record, *store, run_id, po);
  RunStore(*store).FinishRun(run_id, RunStatus::kFinished);
  PrintSpeed(a, s, sgbm_before, SgbmOnlySeconds(record, reference_frames, a.block_size));
  std::vector<FrameTime> times;
  for (const FrameRow& f : RunStore(*store).Frames()) times.push_back({f.frame, f.timestamp_s});
  const auto truth = ReadDiameterCsv(truth_dir / "diameters.csv");
  const auto ms = ResultStore(*store).Measurements();
  std::printf("\n== accuracy against the simulator's truth (calibration: %s) ==\n",
              a.calibration.c_str());
  std::fputs(FormatMetricsTable(CompareWithReference(ms, times, truth)).c_str(), stdout);
  const auto pooled = PoolMetrics(ms, times, truth);
  std::fputs(FormatMetricsTable(pooled).c_str(), stdout);
  const sim::SimRig rig(config);
  const ShiftErrors e = PrintShiftErrors(*store, rig);
  PrintEstimateErrors(ResultStore(*store).StaggerEstimates(), rig);
  const bool ok = PrintBars(pooled, s, e);
  return a.check && !ok ? 1 : 0;
}
