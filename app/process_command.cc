#include <CLI/CLI.hpp>

#include <cstdio>
#include <thread>

#include <fmt/core.h>

#include "analysis/monitoring/metrics.h"
#include "analysis/processing/field_processing.h"
#include "analysis/processing/record_processing.h"
#include "analysis/results/result_store.h"
#include "app/cluster_plan.h"
#include "app/commands.h"
#include "app/mode_option.h"
#include "app/number_list.h"
#include "app/progress_bar.h"
#include "app/stop_signal.h"
#include "core/database/run_store.h"
#include "core/util/error.h"
#include "core/util/version.h"
#include "reports/csv_export.h"

namespace tubescope::app {
std::string ProcessReport(const ProcessSummary& s) {
  std::string out = fmt::format(
      "frames in range {}: {} processed, {} already done (skipped), {} failed  ({:.1f} s",
      s.frames_in_range, s.processed, s.skipped, s.failures.size(), s.seconds);
  if (s.processed > 0) out += fmt::format(", {:.2f} s per frame", s.seconds / s.processed);
  out += ")\n";
  if (!s.mean_timings.empty()) {
    out += "mean time per frame by stage:\n";
    for (const StageTiming& t : s.mean_timings) {
      out += fmt::format("  {:<24} {:>7.3f} s\n", t.stage, t.seconds);
    }
  }
  for (const auto& [frame, reason] : s.failures) {
    out += fmt::format("FAILED frame {}: {}\n", frame, reason);
  }
  const std::size_t shown = std::min<std::size_t>(s.warnings.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) out += "warning: " + s.warnings[i] + "\n";
  if (s.warnings.size() > shown) {
    out += fmt::format("({} more warnings)\n", s.warnings.size() - shown);
  }
  return out;
}

std::string MetricsReport(const TestRecord& record, Database& db) {
  const auto laser = record.LaserReadings();
  if (!laser) return "no reference/laser.csv: no metrics against the laser\n";
  std::vector<FrameTime> times;
  for (const FrameRow& f : RunStore(db).Frames()) times.push_back({f.frame, f.timestamp_s});
  const auto measurements = ResultStore(db).Measurements();
  std::string out = "diameters against reference/laser.csv (M = largest |error|):\n";
  out += FormatMetricsTable(CompareWithReference(measurements, times, *laser));
  out += FormatMetricsTable(PoolMetrics(measurements, times, *laser))
             .substr(FormatMetricsTable({}).size());  // pooled rows, no second header
  return out;
}

ProcessSummary RunProcessing(const TestRecord& record, Database& db,
                             const ProcessOptions& options) {
  RunStore runs(db);
  const auto run_id = runs.BeginRun({"process", SoftwareVersion(), OptionsJson(options)});
  ProcessSummary summary;
  StopOnSignal stop;  // SIGINT/SIGTERM: finish the frames in flight, leave the rest pending
  try {
    summary = ProcessRecord(record, db, run_id, options, MakeProgressBar(), StopFlag(g_stop));
    if (options.fields.enabled && summary.not_started == 0) {
      const FieldSummary fields =
          ProcessFields(record, db, run_id, options, MakeProgressBar(), StopFlag(g_stop));
      summary.not_started += fields.not_started;
      summary.field_report = FieldReport(fields);
    }
    runs.FinishRun(run_id,
                   summary.not_started > 0 ? RunStatus::kInterrupted : RunStatus::kFinished);
  } catch (...) {
    runs.FinishRun(run_id, RunStatus::kFailed);
    throw;
  }
  std::fputs(ProcessReport(summary).c_str(), stdout);
  std::fputs(summary.field_report.c_str(), stdout);
  return summary;
}

int RunProcess(const std::string& record_dir, const std::string& results_dir,
               const ProcessOptions& options) {
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  options.Check(record.rig());  // before anything is written
  record.PrepareResults();
  auto db = Database::Open(record.database_path());
  RunStore runs(*db);
  const ProcessSummary summary = RunProcessing(record, *db, options);
  if (summary.not_started > 0) {
    std::fprintf(stderr,
                 "tubescope: stopped by a signal: the frames in progress were finished and "
                 "stored, %d stay pending; run the same `tubescope process` again to continue\n",
                 summary.not_started);
    return 130;
  }
  std::fputs(MetricsReport(record, *db).c_str(), stdout);
  const FrameCounts c = runs.CountFrames();
  std::printf("record: %d frames done, %d failed, %d pending; database %s\n", c.done, c.failed,
              c.pending, record.database_path().c_str());
  return summary.failures.empty() ? 0 : 3;
}

namespace {

struct ProcessArgs {
  std::string record, results, frames;
  int jobs = 2;
  bool force = false, mesh_uncorrected = false, no_mesh_files = false, save_clouds = false;
  std::string reference_pair, stagger_model;
  Mesher mesher = PipelineOptions{}.mesher;
  Matcher matcher = StereoOptions{}.matcher;
  DicImages dic_images = StereoOptions{}.dic_images;
  FitWeights fit_weights = PipelineOptions{}.fit_weights;
  SectionAxis section_axis = PipelineOptions{}.section_axis;
  StaggerMode stagger = PipelineOptions{}.stagger_method;
  int uncertainty_samples = UncertaintyOptions{}.samples;
  int uncertainty_draw_stride = UncertaintyOptions{}.draw_stride;
  bool no_fields = false;
  std::optional<int> reference_frame;
  FieldOptions fields;
  bool slurm = false;
  SlurmSettings cluster;
};

// The record, the frames, the jobs, what is written and how a frame is matched and meshed.
void AddProcessOptions(CLI::App& cmd, ProcessArgs& a) {
  cmd.add_option("record", a.record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd.add_option("--results", a.results, "Write results here instead of <record>/results");
  cmd.add_option("--frames", a.frames, "Frame range A:B (inclusive; A:, :B and A also work)");
  cmd.add_option("--jobs", a.jobs, "Frames processed at once (0 = one per 2 cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--force", a.force, "Redo frames that are already done");
  cmd.add_flag("--mesh-uncorrected", a.mesh_uncorrected,
               "Also mesh the uncorrected cloud (mesh-based uncorrected diameters; ~1 s more "
               "per frame)");
  cmd.add_flag("--no-mesh-files", a.no_mesh_files, "Do not write results/meshes/NNNNNN.ply");
  AddModeOption(cmd, "--mesher", a.mesher,
                "height_field (radius on an angle x height grid around the fitted axis, fast) or "
                "poisson (PCL, ~1 s a frame)");
  AddModeOption(cmd, "--matcher", a.matcher,
                "dic (the default: SGBM on the pair downscaled by 2 as the start, each point "
                "of a 2 mm grid refined by image correlation; diameter and stagger errors a "
                "third to a quarter of SGBM's, no slower) or sgbm (OpenCV's semi-global "
                "matching alone, 1/16 px; docs/analysis.md)");
  AddModeOption(cmd, "--dic-images", a.dic_images,
                "dic: match in the rectified images (the default; inside the live budget) or "
                "in the raw ones, along the epipolar curve on the left camera's own pixels "
                "(no resampling: diameter MAE lower on 4 of the 6 simulator presets, ~25 % "
                "more time a frame; docs/analysis.md)");
  AddModeOption(cmd, "--fit-weights", a.fit_weights,
                "dic: weigh each point by its matching sigma in the cylinder and section "
                "circle fits (fits, the default: the circle-fit diameters' largest error "
                "lower on every preset), the stagger fit (stagger: worse on 5 of 6), both "
                "(all) or none (docs/analysis.md)");
  AddModeOption(cmd, "--section-axis", a.section_axis,
                "rest: every frame's sections perpendicular to the specimen's axis at rest (the "
                "record's first frame), so a section's height stays put while the column "
                "sways (the default); frame: perpendicular to each frame's own fitted axis "
                "(docs/record-format.md)");
}

// The displacement and strain fields (docs/tracking.md).
void AddFieldOptions(CLI::App& cmd, ProcessArgs& a) {
  cmd.add_flag("--no-fields", a.no_fields,
               "Do not follow material points: no displacement or strain fields (they are made "
               "by default after the frames, results/fields/NNNNNN.field)");
  cmd.add_option("--reference", a.reference_frame,
                 "The fields' reference frame, where displacement and strain are zero (default: "
                 "the first done frame)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--field-step", a.fields.grid_step_px,
                 "Material points every this many pixels of each pair's left image")
      ->capture_default_str();
  cmd.add_option("--field-max-spacing", a.fields.max_spacing_mm,
                 "...or a smaller step, so the points are at most this far apart on the tube "
                 "(mm; 0: the step alone)")
      ->capture_default_str();
  cmd.add_option("--field-subset", a.fields.track.subset_radius,
                 "Half-size of a material point's subset (px; the subset is 2r+1 square)")
      ->capture_default_str();
  cmd.add_option("--field-prefilter", a.fields.track.prefilter_sigma_px,
                 "Gaussian smoothing of the images before matching (px; 0: none; less "
                 "interpolation bias and noise)")
      ->capture_default_str();
  cmd.add_option("--field-max-residual", a.fields.track.max_residual_ratio,
                 "Lose a match whose residual exceeds this many times the image noise's (a "
                 "changed pattern: flaking paint; holes instead of noisy strain there; 0: no "
                 "limit; docs/tracking.md)")
      ->capture_default_str();
  cmd.add_option("--field-stagger-hold", a.fields.stagger_hold_mm,
                 "Hold a pair's stagger shift in the fields while each frame's estimate stays "
                 "within this distance of it (the rig unmoved: its estimates' scatter is no "
                 "displacement; mm; 0: every frame's own estimate; docs/tracking.md)")
      ->capture_default_str();
  cmd.add_option("--field-max-incidence", a.fields.max_incidence_deg,
                 "Follow points only where the tube faces both cameras of the pair within this "
                 "angle (deg; larger: more of the tube, noisier strain at the edges of each "
                 "pair's view; docs/tracking.md)")
      ->capture_default_str();
  cmd.add_option("--field-update-lost", a.fields.update_lost_fraction,
                 "Move a pair's reference to the previous frame when more than this share of "
                 "the points it followed there is lost (kept when that follows more points; "
                 "1: never)")
      ->capture_default_str();
  cmd.add_option("--field-reanchor-load", a.fields.reanchor_load_fraction,
                 "Frames at most this share of the loading history's largest load are at zero "
                 "load: a pair whose reference moved returns to the first one there (0: never)")
      ->capture_default_str();
  cmd.add_option("--strain-window", a.fields.strain.window_mm,
                 "Radius of the strain window on the reference surface (mm; larger: less noise, "
                 "less detail; the measured trade-off in docs/tracking.md)")
      ->capture_default_str();
  cmd.add_option("--strain-min-window-px", a.fields.min_window_px,
                 "Every strain window spans at least this many pixels of the images where the "
                 "tube is nearest: a rig with fewer pixels per mm gets proportionally wider "
                 "windows (the same noise; 0: the windows in mm as given)")
      ->capture_default_str();
  cmd.add_option("--strain-cubic-window", a.fields.strain.cubic_window_mm,
                 "The displacement's third-order part, which biases the strain at a bulge's "
                 "flank, is taken from a cubic fit over this wider window (mm; 0: not)")
      ->capture_default_str();
  cmd.add_option("--strain-sigma-target", a.fields.strain.sigma_target,
                 "Where a point's hoop or axial strain sigma exceeds this (mm/mm), its window "
                 "grows to bring it there, up to --strain-max-window, unless the wider reading "
                 "disagrees (a bulge; 0: the window everywhere)")
      ->capture_default_str();
  cmd.add_option("--strain-max-window", a.fields.strain.max_window_mm,
                 "The largest grown strain window (mm)")
      ->capture_default_str();
  cmd.add_option("--strain-widen-misfit", a.fields.strain.widen_by_misfit,
                 "Widen each strain's sigma where its window's fit leaves residuals above the "
                 "points' own sigmas (a shape the fit cannot follow; 0: from those sigmas alone)")
      ->capture_default_str();
}

// The sigmas, the stagger correction, the clouds saved and the cluster.
void AddProcessMoreOptions(CLI::App& cmd, ProcessArgs& a) {
  cmd.add_option("--uncertainty-samples", a.uncertainty_samples,
                 "Calibrations drawn from the calibration's covariance per frame for each "
                 "diameter's sigma (0 = no sigma; each draw costs ~the frame's fits again; "
                 "docs/uncertainty.md)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd.add_option("--uncertainty-draw-stride", a.uncertainty_draw_stride,
                 "Every Nth point of each pair's cloud is moved by the draws (1 = all; fewer "
                 "points cost less, the draws' changes then taken from those points; "
                 "docs/uncertainty.md)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd.add_option("--reference-pair", a.reference_pair,
                 "Pair that stays put; the others are moved onto it (default: the first pair)");
  AddModeOption(cmd, "--stagger", a.stagger,
                "Stagger correction: geometric (slices fitted with circles, the default), "
                "learned (the PointNet++ network, --stagger-model) or both (both stored, "
                "the geometric one applied; the report compares them; docs/stagger-learned.md)");
  cmd.add_option("--stagger-model", a.stagger_model,
                 "The learned stagger's model (.pt, from tubescope train-stagger; default: the "
                 "model shipped in models/)")
      ->check(CLI::ExistingFile);
  cmd.add_flag("--save-clouds", a.save_clouds,
               "Also write each pair's filtered cloud, results/clouds/NNNNNN_<pair>.pcd (the "
               "training data of tubescope train-stagger)");
  AddFieldOptions(cmd, a);
  cmd.add_flag("--slurm", a.slurm,
               "Process on a Slurm cluster instead: a job array (one task per chunk of frames, "
               "each into its own shard under results/shards/), a merge job after it; prints "
               "the job ids (tubescope status follows them; docs/cluster.md)");
  cmd.add_option("--frames-per-task", a.cluster.frames_per_task,
                 "With --slurm: frames per task (one chunk each)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  AddSlurmOptions(cmd, a.cluster, "With --slurm: ");
}

ProcessOptions ProcessOptionsOf(const ProcessArgs& a) {
  ProcessOptions o;
  o.save_clouds = a.save_clouds;
  o.pipeline.stagger_method = a.stagger;
  o.pipeline.stagger_model = a.stagger_model;
  const FrameBounds frames = ParseFrameRange(a.frames);
  o.first_frame = frames.first;
  o.last_frame = frames.last;
  o.jobs =
      a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / 2);
  o.force = a.force;
  o.save_mesh = !a.no_mesh_files;
  o.pipeline.mesh_uncorrected = a.mesh_uncorrected;
  o.pipeline.reference_pair = a.reference_pair;
  o.pipeline.mesher = a.mesher;
  o.pipeline.stereo.matcher = a.matcher;
  o.pipeline.stereo.dic_images = a.dic_images;
  o.pipeline.fit_weights = a.fit_weights;
  o.pipeline.section_axis = a.section_axis;
  o.pipeline.uncertainty.samples = a.uncertainty_samples;
  o.pipeline.uncertainty.draw_stride = a.uncertainty_draw_stride;
  o.fields = a.fields;
  o.fields.enabled = !a.no_fields;
  o.fields.reference_frame = a.reference_frame;
  return o;
}

}  // namespace

void RegisterProcess(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "process",
      "Reconstruct both pairs, correct the stagger, fit the specimen frame, mesh and measure "
      "the section diameters of every frame (resumable: frames already done are skipped)");
  cmd->footer(
      "Exit status: 0 all frames done, 3 finished but some frames failed (listed with the "
      "reason; the others are stored), 1 error, 2 usage error. Needs results/calibration.yaml "
      "(tubescope calibrate). Details: docs/analysis.md");
  auto a = std::make_shared<ProcessArgs>();
  AddProcessOptions(*cmd, *a);
  AddProcessMoreOptions(*cmd, *a);
  cmd->callback([&action, a] {
    action = [a] {
      const ProcessOptions o = ProcessOptionsOf(*a);
      if (a->slurm) return SubmitProcess(a->record, a->results, o, a->cluster);
      return RunProcess(a->record, a->results, o);
    };
  });
}

}  // namespace tubescope::app
