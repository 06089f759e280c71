#include "app/train_stagger_like.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "acquisition/sim/like_record.h"
#include "acquisition/sim/sim_rig.h"
#include "acquisition/sim/simulate_record.h"
#include "analysis/processing/record_processing.h"
#include "analysis/processing/stagger_training.h"
#include "analysis/results/result_store.h"
#include "analysis/stagger/stagger_net.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "calibration/calibration.h"
#include "core/database/database.h"
#include "core/database/run_store.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace tubescope::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The specimen's axis of the record's first done frame (its corrected cylinder), when the
// record has been processed with this version's schema; else none (rig.yaml's base point).
std::optional<sim::RecordAxis> ProcessedAxis(const TestRecord& record, std::string& source) {
  source = "rig.yaml's base_point_world and up_world (the record is not processed)";
  const DatabaseStatus status = Database::Inspect(record.database_path());
  if (!status.exists || status.frames.done == 0 ||
      status.schema_version != status.latest_schema_version) {
    return std::nullopt;
  }
  auto db = Database::Open(record.database_path());
  const std::vector<int> done = RunStore(*db).FramesWithStatus(FrameStatus::kDone);
  for (int frame : done) {
    for (const CylinderRow& c : ResultStore(*db).Cylinders(frame)) {
      if (c.method != Method::kCorrected) continue;
      source = fmt::format("frame {}'s fitted cylinder", frame);
      return sim::RecordAxis{{c.origin[0], c.origin[1], c.origin[2]},
                             {c.axis[0], c.axis[1], c.axis[2]}};
    }
  }
  return std::nullopt;
}

// The work folder's rig and draws: like.json names the record, the simulator's configuration,
// the frames and the seed (more or fewer records reuse the same draws); a folder made for
// another rig or other draws is refused rather than mixed.
void ClaimWorkFolder(const LikeOptions& o, const sim::SimConfig& like) {
  const fs::path& work = o.work;
  const std::string& record = o.record;
  fs::create_directories(work);
  const fs::path stamp = work / "like.json";
  const nlohmann::json mine = {{"record", fs::absolute(record).lexically_normal().string()},
                               {"config", nlohmann::json::parse(sim::DescribeConfig(like))},
                               {"frames", o.frames},
                               {"seed", o.seed}};
  std::ifstream in(stamp);
  if (in) {
    const nlohmann::json theirs = nlohmann::json::parse(in, nullptr, false);
    if (theirs != mine) {
      throw Error(fmt::format(
          "{}: expected a work folder made for {} with these draws, and it holds records of "
          "another rig or version (see {}); use another --work or remove it",
          work.string(), record, stamp.string()));
    }
    return;
  }
  WriteTextAtomically(stamp, mine.dump(2) + "\n");
}

// Renders `config` to `record` (and its truth beside it) through a temporary name, so that a
// record that exists is whole.
void SimulateWhole(const sim::SimConfig& config, const fs::path& record) {
  const fs::path tmp = record.parent_path() / ("." + record.filename().string() + ".partial");
  const fs::path tmp_truth = sim::DefaultTruthDir(tmp), truth = sim::DefaultTruthDir(record);
  fs::remove_all(tmp);
  fs::remove_all(tmp_truth);
  sim::SimulateRecord(config, tmp, tmp_truth, MakeProgressBar());
  fs::remove_all(truth);  // a stale truth of a record never completed
  fs::rename(tmp_truth, truth);
  fs::rename(tmp, record);
}

// Processes what is not done yet: exact calibration, each pair's cloud saved, no sigmas (as
// `tubescope process` does: the run recorded, a signal leaving the rest pending).
void ProcessForTraining(const fs::path& dir) {
  const TestRecord record = TestRecord::Open(dir);
  record.PrepareResults();
  if (!fs::is_regular_file(record.calibration_yaml_path())) {
    fs::copy_file(sim::DefaultTruthDir(dir) / "calibration.yaml", record.calibration_yaml_path());
  }
  ProcessOptions o;
  o.save_clouds = true;
  o.save_mesh = false;
  o.pipeline.uncertainty.samples = 0;
  o.fields.enabled = false;  // training reads the clouds only
  auto db = Database::Open(record.database_path());
  if (RunProcessing(record, *db, o).not_started > 0) {
    throw Error(fmt::format("{}: stopped by a signal; run the same command again to continue",
                            dir.string()));
  }
}

bool Processed(const fs::path& dir) {
  const DatabaseStatus s = Database::Inspect(dir / "results" / "tubescope.db");
  return s.exists && s.frames.total() > 0 && s.frames.pending == 0;
}

struct RecordErrors {
  std::vector<double> learned, geometric, augmented;
  double max_shift_mm = 0.;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The held-out record's errors: the learned shift as applied and on augmented draws (from its
// saved clouds), the geometric fit's from its store, against the draw's truth.
RecordErrors ErrorsOf(const StaggerNet& net, const fs::path& dir, const sim::SimConfig& config,
                      const AugmentOptions& augment) {
  RecordErrors e;
  const std::vector<StaggerSample> samples = LoadStaggerSamples(dir);
  for (const StaggerSample& s : samples) {
    e.learned.push_back((PredictStaggerShift(s.cloud, net, {}) - s.shift).norm());
    e.max_shift_mm = std::max(e.max_shift_mm, s.shift.norm());
  }
  e.augmented = StaggerErrors(net, samples, augment, 8, 7u);
  const sim::SimRig sim(config);
  const Rig& rig = sim.rig();
  const std::string& a = rig.cameras.at(rig.pairs.at(0).left).id;
  const std::string& b = rig.cameras.at(rig.pairs.at(1).left).id;
  auto db = Database::Open(dir / "results" / "tubescope.db");
  const ResultStore store(*db);
  for (int frame : RunStore(*db).FramesWithStatus(FrameStatus::kDone)) {
    const Eigen::Vector3d t = sim.ShiftAt(frame, b) - sim.ShiftAt(frame, a);  // P_M, world
    for (const Stagger& s : store.FrameStagger(frame)) {
      if (s.pair == rig.pairs[1].id) {
        e.geometric.push_back(std::hypot(s.px_mm - t.x(), s.pz_mm - t.z()));
      }
    }
  }
  return e;
}

LikeValidationRow RowOf(const std::string& name, const RecordErrors& e) {
  LikeValidationRow r;
  r.record = name;
  r.frames = static_cast<int>(e.learned.size());
  r.max_shift_mm = e.max_shift_mm;
  r.learned_median = Quantile(e.learned, 0.5);
  r.learned_p90 = Quantile(e.learned, 0.9);
  r.learned_max = Quantile(e.learned, 1.);
  r.geometric_median = Quantile(e.geometric, 0.5);
  r.geometric_max = Quantile(e.geometric, 1.);
  r.augmented_median = Quantile(e.augmented, 0.5);
  r.augmented_p90 = Quantile(e.augmented, 0.9);
  return r;
}

}  // namespace

std::vector<LikeValidationRow> ValidateLikeModel(const fs::path& model, const LikeRecordSet& set,
                                                 const AugmentOptions& augment) {
  const auto net = StaggerNet::Load(model);
  std::vector<LikeValidationRow> rows;
  RecordErrors all;
  for (std::size_t i = 0; i < set.validation.size(); ++i) {
    const RecordErrors e = ErrorsOf(*net, set.validation[i], set.validation_configs.at(i), augment);
    rows.push_back(RowOf(fs::path(set.validation[i]).filename().string(), e));
    all.learned.insert(all.learned.end(), e.learned.begin(), e.learned.end());
    all.geometric.insert(all.geometric.end(), e.geometric.begin(), e.geometric.end());
    all.augmented.insert(all.augmented.end(), e.augmented.begin(), e.augmented.end());
    all.max_shift_mm = std::max(all.max_shift_mm, e.max_shift_mm);
  }
  rows.push_back(RowOf("pooled", all));
  return rows;
}

std::string FormatLikeValidation(const std::vector<LikeValidationRow>& rows) {
  std::string out =
      fmt::format("{:<15} {:>6} {:>10} | {:>22} | {:>16} | {:>18}\n", "held-out record", "frames",
                  "max shift", "learned med/p90/max mm", "geometric med/max", "augmented med/p90");
  for (const LikeValidationRow& r : rows) {
    out += fmt::format(
        "{:<15} {:>6} {:>10.2f} | {:>6.3f} {:>7.3f} {:>7.3f} | {:>7.3f} {:>8.3f} | "
        "{:>8.3f} {:>9.3f}\n",
        r.record, r.frames, r.max_shift_mm, r.learned_median, r.learned_p90, r.learned_max,
        r.geometric_median, r.geometric_max, r.augmented_median, r.augmented_p90);
  }
  return out;
}

std::string LikeValidationJson(const std::vector<LikeValidationRow>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const LikeValidationRow& r : rows) {
    a.push_back({{"record", r.record},
                 {"frames", r.frames},
                 {"max_shift_mm", r.max_shift_mm},
                 {"learned_median_mm", r.learned_median},
                 {"learned_p90_mm", r.learned_p90},
                 {"learned_max_mm", r.learned_max},
                 {"geometric_median_mm", r.geometric_median},
                 {"geometric_max_mm", r.geometric_max},
                 {"augmented_median_mm", r.augmented_median},
                 {"augmented_p90_mm", r.augmented_p90}});
  }
  return a.dump();
}

LikeRecordSet PrepareLikeRecords(const LikeOptions& o) {
  const TestRecord record = TestRecord::Open(o.record);
  if (!fs::is_regular_file(record.calibration_yaml_path())) {
    throw Error(fmt::format("{}: no calibration ({}): run tubescope calibrate first", o.record,
                            record.calibration_yaml_path().string()));
  }
  LikeRecordSet set;
  const auto axis = ProcessedAxis(record, set.axis_source);
  const sim::SimConfig like =
      sim::LikeRecord(record.rig(), Calibration::Load(record.calibration_yaml_path()), axis);
  ClaimWorkFolder(o, like);
  std::printf("simulating %d + %d records like %s (specimen axis from %s) in %s\n", o.records,
              o.validation, o.record.c_str(), set.axis_source.c_str(), o.work.c_str());
  const int total = o.records + o.validation;
  for (int i = 0; i < total; ++i) {
    const bool held_out = i >= o.records;
    const int k = held_out ? i - o.records : i;
    const std::string name = fmt::format("{}-{:02d}", held_out ? "validation" : "train", k);
    const fs::path dir = o.work / name;
    const sim::SimConfig c =
        sim::DrawLikeRecord(like, o.seed * 1000ull + (held_out ? 500u : 0u) + k, o.frames);
    (held_out ? set.validation : set.train).push_back(dir.string());
    if (held_out) set.validation_configs.push_back(c);
    if (fs::is_directory(dir) && Processed(dir)) {
      ++set.reused;
      continue;
    }
    std::printf("like %s (%d of %d): %s\n", name.c_str(), i + 1, total, dir.c_str());
    std::fflush(stdout);
    auto t0 = Clock::now();
    if (!fs::is_directory(dir)) SimulateWhole(c, dir);
    set.simulate_s += SecondsSince(t0);
    t0 = Clock::now();
    ProcessForTraining(dir);
    set.process_s += SecondsSince(t0);
  }
  return set;
}

}  // namespace tubescope::app
