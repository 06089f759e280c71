#include "analysis/processing/stagger_training.h"

#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>

#include <fmt/core.h>

#include "analysis/cloud/cloud_io.h"
#include "analysis/processing/record_processing.h"
#include "core/record/test_record.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

// frame -> true world shift of each pair's cameras, from the simulator's truth.yaml.
std::map<int, std::map<std::string, Eigen::Vector3d>> TruthShifts(const fs::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  if (!fs.isOpened()) throw Error(file.string() + ": cannot be read");
  std::map<int, std::map<std::string, Eigen::Vector3d>> out;
  for (const cv::FileNode& f : fs["frames"]) {
    const int frame = static_cast<int>(f["frame"]);
    const cv::FileNode shifts = f["pair_shift_mm"];
    for (auto it = shifts.begin(); it != shifts.end(); ++it) {
      cv::Mat m;
      (*it) >> m;
      if (m.total() != 3)
        throw Error(
            fmt::format("{}: frame {}: pair_shift_mm is not 3 numbers", file.string(), frame));
      m.convertTo(m, CV_64F);
      out[frame][(*it).name()] = {m.at<double>(0), m.at<double>(1), m.at<double>(2)};
    }
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// One training batch: `o.batch` frames drawn from `train`, each augmented afresh.
std::vector<StaggerNetInput> DrawBatch(const std::vector<StaggerSample>& train,
                                       const StaggerTrainOptions& o, std::mt19937& rng,
                                       std::vector<Eigen::Vector2d>& shifts) {
  std::uniform_int_distribution<std::size_t> pick(0, train.size() - 1);
  std::vector<StaggerNetInput> batch;
  shifts.clear();
  for (int k = 0; k < o.batch; ++k) {
    Eigen::Vector2d shift;
    const StaggerCloud c = Augment(train[pick(rng)], o.augment, rng, shift);
    batch.push_back(MakeNetInput(c, o.net.points_per_pair, rng));
    shifts.push_back(shift);
  }
  return batch;
}

}  // namespace

std::vector<StaggerSample> LoadStaggerSamples(const fs::path& record_dir,
                                              const StaggerOptions& band) {
  const TestRecord record = TestRecord::Open(record_dir);
  const Rig& rig = record.rig();
  if (rig.pairs.size() != 2) {
    throw Error(fmt::format("{}: the rig has {} pairs; the learned stagger needs 2",
                            record_dir.string(), rig.pairs.size()));
  }
  const fs::path truth = fs::path(record_dir.string() + ".truth") / "truth.yaml";
  if (!fs::is_regular_file(truth)) {
    throw Error(
        fmt::format("{}: no simulator truth ({}): training needs records with known "
                    "shifts (tubescope simulate)",
                    record_dir.string(), truth.string()));
  }
  const auto shifts = TruthShifts(truth);
  const std::string& a = rig.pairs[0].id;
  const std::string& b = rig.pairs[1].id;
  std::vector<StaggerSample> out;
  for (const FrameEntry& e : record.Frames()) {
    const fs::path fa = record.ResultPath(PairCloudPath(e.frame, a));
    const fs::path fb = record.ResultPath(PairCloudPath(e.frame, b));
    const auto t = shifts.find(e.frame);
    if (!fs::is_regular_file(fa) || !fs::is_regular_file(fb) || t == shifts.end()) continue;
    const Eigen::Vector3d world = t->second.at(b) - t->second.at(a);
    StaggerSample s;
    s.cloud = ToStaggerFrame(LoadCloud(fa), LoadCloud(fb), rig.specimen.base_point_world,
                             rig.specimen.up_world, band);
    s.shift = WorldToStaggerFrame(world, rig.specimen.up_world);
    s.source = fmt::format("{} frame {}", record_dir.filename().string(), e.frame);
    if (s.cloud.reference.empty() || s.cloud.moved.empty()) continue;
    out.push_back(std::move(s));
  }
  if (out.empty()) {
    throw Error(fmt::format(
        "{}: no frame has both pairs' clouds in {} (run tubescope process {} "
        "--save-clouds)",
        record_dir.string(), record.ResultPath("clouds").string(), record_dir.string()));
  }
  return out;
}

std::vector<double> StaggerErrors(const StaggerNet& net, const std::vector<StaggerSample>& samples,
                                  const AugmentOptions& augment, int draws, unsigned seed) {
  std::vector<double> errors;
  std::vector<StaggerNetInput> batch;
  std::vector<Eigen::Vector2d> truth;
  auto flush = [&] {
    const auto predicted = net.Predict(batch);
    for (std::size_t i = 0; i < predicted.size(); ++i)
      errors.push_back((predicted[i] - truth[i]).norm());
    batch.clear();
    truth.clear();
  };
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (int d = 0; d < draws; ++d) {
      std::mt19937 rng(seed + static_cast<unsigned>(i * 1000 + d));
      Eigen::Vector2d shift;
      const StaggerCloud c = Augment(samples[i], augment, rng, shift);
      batch.push_back(MakeNetInput(c, net.config().points_per_pair, rng));
      truth.push_back(shift);
      if (batch.size() == 16) flush();
    }
  }
  if (!batch.empty()) flush();
  return errors;
}

StaggerTrainingSummary TrainStagger(const std::vector<StaggerSample>& samples,
                                    const StaggerTrainOptions& o, const fs::path& out,
                                    const ProgressCallback& progress) {
  if (samples.size() < 2) throw Error("train-stagger: at least 2 frames are needed");
  SetTorchThreads(o.threads);
  const auto start = std::chrono::steady_clock::now();
  std::mt19937 rng(o.seed);
  std::vector<std::size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const std::size_t n_val = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(o.validation_fraction * samples.size())), 1,
      samples.size() - 1);
  std::vector<StaggerSample> train, val;
  for (std::size_t i = 0; i < order.size(); ++i)
    (i < n_val ? val : train).push_back(samples[order[i]]);

  auto net = o.init.empty() ? StaggerNet::Create(o.net, o.seed) : StaggerNet::Load(o.init);
  StaggerTrainingSummary report;
  report.train_frames = static_cast<int>(train.size());
  report.validation_frames = static_cast<int>(val.size());
  report.parameters = net->parameters();
  double best = 1e300;
  const int total_steps = o.epochs * o.steps_per_epoch;
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    double loss = 0.;
    for (int step = 0; step < o.steps_per_epoch; ++step) {
      const double progress_f = ((epoch - 1) * o.steps_per_epoch + step) / double(total_steps);
      const double lr =
          o.learning_rate * (0.01 + 0.99 * 0.5 * (1. + std::cos(std::numbers::pi * progress_f)));
      std::vector<Eigen::Vector2d> shifts;
      const std::vector<StaggerNetInput> batch = DrawBatch(train, o, rng, shifts);
      loss += net->TrainStep(batch, shifts, lr);
      Report(progress,
             {"train", static_cast<std::size_t>((epoch - 1) * o.steps_per_epoch + step + 1),
              static_cast<std::size_t>(total_steps), fmt::format("epoch {}", epoch)});
    }
    const std::vector<double> errors = StaggerErrors(*net, val, o.augment, o.validation_draws, 7u);
    EpochStats s;
    s.epoch = epoch;
    s.train_loss = loss / o.steps_per_epoch;
    s.validation_median_mm = Median(errors);
    s.validation_p90_mm = Quantile(errors, 0.9);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.epochs.push_back(s);
    if (s.validation_median_mm < best) {
      best = s.validation_median_mm;
      report.best_epoch = epoch;
      net->Save(out);
    }
    Report(progress, {"validate", static_cast<std::size_t>(epoch * o.steps_per_epoch),
                      static_cast<std::size_t>(total_steps),
                      fmt::format("epoch {}: loss {:.4f}, validation median {:.3f} mm", epoch,
                                  s.train_loss, s.validation_median_mm)});
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace tubescope
