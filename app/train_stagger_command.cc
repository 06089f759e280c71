// `tubescope train-stagger`: the learned stagger correction's network from processed simulated
// records (docs/stagger-learned.md).
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "analysis/processing/stagger_rig.h"
#include "analysis/processing/stagger_training.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "app/train_stagger_like.h"
#include "calibration/calibration.h"
#include "core/record/test_record.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/version.h"
#include "reports/chart.h"

namespace tubescope::app {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::vector<std::string> records;
  LikeOptions like;  // like.record non-empty: train-stagger --like
  std::string out;
  StaggerTrainOptions options;
  std::string command_line;
};

void WriteLossChart(const StaggerTrainingSummary& r, const fs::path& png) {
  ChartSeries loss{"training loss (x10, normalized shift)", {}, {}, {30, 100, 220}};
  ChartSeries val{"validation median shift error (mm)", {}, {}, {230, 120, 20}};
  for (const EpochStats& e : r.epochs) {
    loss.x.push_back(e.epoch);
    loss.y.push_back(10. * e.train_loss);
    val.x.push_back(e.epoch);
    val.y.push_back(e.validation_median_mm);
  }
  ChartOptions o;
  o.title = "train-stagger: loss and validation error per epoch";
  o.x_title = "epoch";
  o.y_title = "loss x10 / error (mm)";
  const cv::Mat image = RenderChart({loss, val}, o);
  WriteAtomically(png, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) throw Error(WriteFailure(png));
  });
}

nlohmann::json Provenance(const TrainArgs& a, const StaggerTrainingSummary& r,
                          const StaggerRigEnvelope& rigs) {
  const StaggerTrainOptions& o = a.options;
  nlohmann::json j;
  j["software"] = SoftwareVersion();
  j["command"] = a.command_line;
  // The rigs the model was trained for: process --stagger learned refuses others.
  j["rig"] = nlohmann::json::parse(StaggerRigEnvelopeJson(rigs));
  j["seed"] = o.seed;
  j["epochs"] = o.epochs;
  j["steps_per_epoch"] = o.steps_per_epoch;
  j["batch"] = o.batch;
  j["learning_rate"] = o.learning_rate;
  j["threads"] = o.threads;
  j["init"] = o.init;
  j["train_frames"] = r.train_frames;
  j["validation_frames"] = r.validation_frames;
  j["parameters"] = r.parameters;
  j["best_epoch"] = r.best_epoch;
  j["seconds"] = r.seconds;
  for (const EpochStats& e : r.epochs) {
    j["history"].push_back({{"epoch", e.epoch},
                            {"train_loss", e.train_loss},
                            {"validation_median_mm", e.validation_median_mm},
                            {"validation_p90_mm", e.validation_p90_mm},
                            {"seconds", e.seconds}});
  }
  return j;
}

// The training records' rigs, and with --like the record's own (the model is for it).
StaggerRigEnvelope TrainingRigs(const TrainArgs& a, const std::vector<std::string>& records) {
  StaggerRigEnvelope rigs = RecordsRigEnvelope(records);
  if (!a.like.record.empty()) {
    const TestRecord like = TestRecord::Open(a.like.record);
    rigs.Add(
        MeasureStaggerRigGeometry(like.rig(), Calibration::Load(like.calibration_yaml_path())));
  }
  return rigs;
}

void PrintEpochs(const StaggerTrainingSummary& r) {
  std::printf("\n%-6s %12s %14s %12s %9s\n", "epoch", "train loss", "val median mm", "val p90 mm",
              "seconds");
  for (const EpochStats& e : r.epochs) {
    std::printf("%-6d %12.5f %14.3f %12.3f %9.0f\n", e.epoch, e.train_loss, e.validation_median_mm,
                e.validation_p90_mm, e.seconds);
  }
}

// With --like: the held-out draws' table, printed and kept in the provenance.
nlohmann::json ValidateLike(const TrainArgs& a, const LikeRecordSet& set, const fs::path& out,
                            double train_s) {
  const std::vector<LikeValidationRow> rows = ValidateLikeModel(out, set, a.options.augment);
  std::printf("\nheld-out draws of %s's rig (never trained on; shift errors in mm):\n%s",
              a.like.record.c_str(), FormatLikeValidation(rows).c_str());
  std::printf(
      "time on this machine: simulate %.0f s, process %.0f s, train %.0f s (%d of %zu "
      "records reused from %s)\n",
      set.simulate_s, set.process_s, train_s, set.reused, set.train.size() + set.validation.size(),
      a.like.work.c_str());
  return {
      {"record", a.like.record},
      {"axis", set.axis_source},
      {"work", a.like.work.string()},
      {"records", a.like.records},
      {"validation_records", set.validation},
      {"frames", a.like.frames},
      {"validation", nlohmann::json::parse(LikeValidationJson(rows))},
      {"seconds", {{"simulate", set.simulate_s}, {"process", set.process_s}, {"train", train_s}}}};
}

int RunTrain(const TrainArgs& a) {
  LikeRecordSet like;
  std::vector<std::string> records = a.records;
  if (!a.like.record.empty()) {
    like = PrepareLikeRecords(a.like);
    records = like.train;
  }
  const StaggerRigEnvelope rigs = TrainingRigs(a, records);  // before hours of training
  std::vector<StaggerSample> samples;
  for (const std::string& r : records) {
    auto s = LoadStaggerSamples(r);
    std::printf("%s: %zu frames\n", r.c_str(), s.size());
    samples.insert(samples.end(), std::make_move_iterator(s.begin()),
                   std::make_move_iterator(s.end()));
  }
  const fs::path out = a.out;
  const StaggerTrainingSummary r = TrainStagger(samples, a.options, out, MakeProgressBar());
  PrintEpochs(r);
  nlohmann::json provenance = Provenance(a, r, rigs);
  provenance["records"] = records;
  if (!a.like.record.empty()) provenance["like"] = ValidateLike(a, like, out, r.seconds);
  const fs::path json = fs::path(out).replace_extension(".json");
  WriteTextAtomically(json, provenance.dump(2) + "\n");
  const fs::path png = fs::path(out).replace_extension(".loss.png");
  try {
    WriteLossChart(r, png);
  } catch (const std::exception& e) {
    log::Warn("the loss curve was not drawn ({}); the numbers are in {}", e.what(), json.string());
  }
  std::printf(
      "\n%s: best epoch %d of %d (validation median %.3f mm), %zu parameters, %d train / "
      "%d validation frames, %.0f s; provenance %s, loss curve %s\n",
      out.string().c_str(), r.best_epoch, static_cast<int>(r.epochs.size()),
      r.epochs.at(r.best_epoch - 1).validation_median_mm, r.parameters, r.train_frames,
      r.validation_frames, r.seconds, json.string().c_str(), png.string().c_str());
  return 0;
}

// Where the training records come from: --records, or --like and its records.
void AddRecordOptions(CLI::App& cmd, TrainArgs& a) {
  auto* records = cmd.add_option("--records", a.records, "Processed simulated record folders")
                      ->check(CLI::ExistingDirectory);
  auto* like = cmd.add_option("--like", a.like.record,
                              "Instead of --records: simulate training and held-out records with "
                              "this record's cameras (its results/calibration.yaml), specimen "
                              "and sections, process them, train, and table the held-out draws")
                   ->check(CLI::ExistingDirectory)
                   ->excludes(records);
  cmd.add_option("--like-records", a.like.records, "--like: training records to simulate")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000))
      ->needs(like);
  cmd.add_option("--like-validation", a.like.validation,
                 "--like: held-out records (other seeds, never trained on)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000))
      ->needs(like);
  cmd.add_option("--like-frames", a.like.frames, "--like: frames a simulated record")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000))
      ->needs(like);
  cmd.add_option("--work", a.like.work,
                 "--like: folder of the simulated records (default <out>.like/; a rerun "
                 "reuses what it holds)")
      ->needs(like);
}

}  // namespace

void RegisterTrainStagger(CLI::App& app, Action& action) {
  CLI::App* cmd = app.add_subcommand(
      "train-stagger",
      "Train the learned stagger correction (PointNet++) on processed simulated records");
  cmd->footer(
      "Each --records record must be simulated (its truth beside it, <record>.truth/) and "
      "processed with --save-clouds; --like REC makes such records itself, like REC's rig. "
      "Writes the model, <out>.json (provenance and the loss history) and <out>.loss.png (needs an "
      "X display; xvfb-run). Details: docs/stagger-learned.md");
  auto a = std::make_shared<TrainArgs>();
  StaggerTrainOptions& o = a->options;
  AddRecordOptions(*cmd, *a);
  cmd->add_option("--out", a->out, "Model file to write (.pt)")->required();
  cmd->add_option("--epochs", o.epochs, "Epochs")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--steps", o.steps_per_epoch, "Optimizer steps per epoch")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--batch", o.batch, "Augmented frames per step")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--learning-rate", o.learning_rate, "Adam's initial step (cosine decay)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o.seed, "Seed of the weights, the split and the augmentation")
      ->capture_default_str();
  cmd->add_option("--validation", o.validation_fraction, "Fraction of the frames held out")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.9));
  cmd->add_option("--init", o.init,
                  "Start from this model's weights instead of random ones (e.g. "
                  "models/stagger-pointnet2.pt, refined for one rig with --like)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--threads", o.threads, "torch threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_option("--max-shift", o.augment.max_shift_mm, "Largest random shift drawn (mm)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([&action, a] {
    if (a->records.empty() && a->like.record.empty()) {
      throw CLI::RequiredError("--records or --like");
    }
    a->like.seed = a->options.seed;
    if (a->like.work.empty()) a->like.work = fs::path(a->out).replace_extension(".like");
    a->command_line = "tubescope train-stagger";
    for (const std::string& r : a->records) a->command_line += " --records " + r;
    if (!a->like.record.empty()) {
      a->command_line += fmt::format(
          " --like {} --like-records {} --like-validation {} "
          "--like-frames {} --work {}",
          a->like.record, a->like.records, a->like.validation, a->like.frames,
          a->like.work.string());
    }
    a->command_line += fmt::format(" --out {} --epochs {} --steps {} --batch {} --seed {}", a->out,
                                   a->options.epochs, a->options.steps_per_epoch, a->options.batch,
                                   a->options.seed);
    if (!a->options.init.empty()) a->command_line += " --init " + a->options.init;
    action = [a] { return RunTrain(*a); };
  });
}

}  // namespace tubescope::app
