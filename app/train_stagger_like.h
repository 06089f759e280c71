// `train-stagger --like REC`: training and held-out records simulated with REC's own cameras,
// specimen and sections (acquisition/sim/like_record.h), processed with their exact calibration
// and --save-clouds, kept in a work folder so that an interrupted run resumes; then the held-out
// draws' validation table (docs/stagger-learned.md, "A model for the lab's own rig").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "acquisition/sim/sim_config.h"
#include "analysis/stagger/learned_stagger.h"

namespace tubescope::app {

struct LikeOptions {
  std::string record;          // the recorded rig (rig.yaml, results/calibration.yaml)
  std::filesystem::path work;  // where the simulated records are kept
  int records = 8;             // training records
  int validation = 2;          // held-out records (other seeds), never trained on
  int frames = 12;             // frames a record
  unsigned seed = 1;           // the draws' seeds: seed * 1000 + index (+ 500 held out)
};

struct LikeRecordSet {
  std::vector<std::string> train, validation;
  std::vector<sim::SimConfig> validation_configs;
  std::string axis_source;  // where the specimen's axis was taken from
  int reused = 0;           // records found simulated and processed in the work folder
  double simulate_s = 0., process_s = 0.;
};

// Simulates and processes what the work folder does not hold yet. Throws Error naming the
// record (no calibration, no two pairs) or the work folder (made for another rig or draws).
LikeRecordSet PrepareLikeRecords(const LikeOptions& options);

struct LikeValidationRow {
  std::string record;
  int frames = 0;
  double max_shift_mm = 0.;  // the largest true shift among its frames
  // |estimate - truth| (mm) over its frames, shifts as simulated: the model as `process`
  // applies it, and the geometric fit's (the record's stored stagger).
  double learned_median = 0., learned_p90 = 0., learned_max = 0.;
  double geometric_median = 0., geometric_max = 0.;
  // The same model on augmented draws of those frames (new shifts up to --max-shift, one net
  // pass; as in training's validation).
  double augmented_median = 0., augmented_p90 = 0.;
};

// One row per held-out record and a last row "pooled" over all their frames.
std::vector<LikeValidationRow> ValidateLikeModel(const std::filesystem::path& model,
                                                 const LikeRecordSet& set,
                                                 const AugmentOptions& augment);
std::string FormatLikeValidation(const std::vector<LikeValidationRow>& rows);
// The rows as a JSON array (for <model>.json's "like").
std::string LikeValidationJson(const std::vector<LikeValidationRow>& rows);

}  // namespace tubescope::app
