// Training the PointNet++ stagger network (`tubescope train-stagger`): samples are
// the processed frames of simulated records (each pair's filtered cloud, saved by
// `process --save-clouds`, and the simulator's true shift), augmented afresh at every step
// (learned_stagger.h); a validation split of the frames, drawn with fixed seeds, picks the
// best epoch. docs/stagger-learned.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/stagger/learned_stagger.h"
#include "analysis/stagger/stagger_net.h"
#include "core/util/progress.h"

namespace tubescope {

// Every frame of `record_dir` with both pairs' clouds in results/clouds and a truth beside the
// record (<record>.truth/truth.yaml): the rig's second pair is the moved one, its label the
// true P_M onto the first. Throws Error naming the record and what it lacks.
std::vector<StaggerSample> LoadStaggerSamples(const std::filesystem::path& record_dir,
                                              const StaggerOptions& band = {});

struct StaggerTrainOptions {
  int epochs = 30;
  int steps_per_epoch = 40;
  int batch = 16;
  double learning_rate = 3e-3;  // cosine decay to 1 % of it over the epochs
  unsigned seed = 1;
  double validation_fraction = 0.2;  // of the frames, never trained on
  int validation_draws = 8;          // augmented draws per validation frame (fixed seeds)
  int threads = 2;
  AugmentOptions augment;
  StaggerNetConfig net;
  // Non-empty: start from this model's weights (and its network shape) instead of random ones,
  // e.g. the shipped model refined for one rig.
  std::string init;
};

struct EpochStats {
  int epoch = 0;
  double train_loss = 0.;
  double validation_median_mm = 0.;  // median shift error over the validation draws
  double validation_p90_mm = 0.;
  double seconds = 0.;  // since training began
};

struct StaggerTrainingSummary {
  std::vector<EpochStats> epochs;
  int best_epoch = 0;  // the saved model's
  int train_frames = 0, validation_frames = 0;
  std::size_t parameters = 0;
  double seconds = 0.;
};

// Trains and saves the best epoch's model to `out` (atomically). Progress per step.
StaggerTrainingSummary TrainStagger(const std::vector<StaggerSample>& samples,
                                    const StaggerTrainOptions& options,
                                    const std::filesystem::path& out,
                                    const ProgressCallback& progress = {});

// Shift errors (mm) of `net` on augmented draws of `samples` (seeded: the same draws for the
// same seed), for validation and tests.
std::vector<double> StaggerErrors(const StaggerNet& net, const std::vector<StaggerSample>& samples,
                                  const AugmentOptions& augment, int draws, unsigned seed);

}  // namespace tubescope
