// `tubescope process --slurm` (the submission), `cluster-task` (one chunk, run by the array
// job), `merge` and `status` (docs/cluster.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <fmt/core.h>

#include "analysis/processing/field_processing.h"
#include "analysis/processing/record_processing.h"
#include "analysis/processing/slurm.h"
#include "analysis/results/shard_store.h"
#include "app/cluster_plan.h"
#include "app/commands.h"
#include "core/database/run_store.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/version.h"

namespace tubescope::app {
namespace fs = std::filesystem;

namespace {

// "0-5,7,9-10"
std::string FrameRanges(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    out += (out.empty() ? "" : ",") + std::to_string(frames[i]) +
           (j > i ? "-" + std::to_string(frames[j]) : "");
    i = j + 1;
  }
  return out;
}

// The frames a run with these options would process (selected, done ones unless --force).
std::vector<int> FramesToDo(const std::vector<FrameEntry>& frames, RunStore& runs,
                            const ProcessOptions& o) {
  std::vector<int> todo;
  for (const FrameEntry& e : frames) {
    if (!o.Selects(e.frame)) continue;
    const auto row = runs.Frame(e.frame);
    if (!o.force && row && row->status == FrameStatus::kDone) continue;
    todo.push_back(e.frame);
  }
  return todo;
}

void PrintSubmitted(const ClusterPlan& p) {
  std::printf(
      "submitted %s: %zu tasks (array job %s), merge job %s (after all succeed), report job %s "
      "(if any fails)\n  plan and logs: %s\n  follow it: tubescope status %s\n",
      p.name.c_str(), p.tasks.size(), p.array_job.c_str(), p.merge_job.c_str(),
      p.report_job.c_str(), p.folder.string().c_str(), p.record.c_str());
}

std::map<std::string, slurm::QueueEntry> AskQueue(const std::vector<ClusterPlan>& plans,
                                                  std::string& problem) {
  std::vector<std::string> jobs;
  for (const ClusterPlan& p : plans) {
    if (!p.array_job.empty()) jobs.push_back(p.array_job);
  }
  if (jobs.empty()) return {};
  if (const auto why = slurm::Missing()) {
    problem = *why;
    return {};
  }
  try {
    return slurm::QueueStates(jobs);
  } catch (const Error& e) {
    problem = e.what();
    return {};
  }
}

// " (Slurm: REASON: what it means)" for a pending task with a reason, else "".
std::string PendingReason(const TaskStatus& s) {
  if (s.queue != "PENDING" || s.reason.empty() || s.reason == "None") return "";
  const std::string meaning = slurm::ReasonMeaning(s.reason);
  return " (Slurm: " + s.reason + (meaning.empty() ? "" : ": " + meaning) + ")";
}

std::string StatusTable(const std::vector<ClusterPlan>& plans,
                        const std::map<std::string, std::vector<TaskStatus>>& status) {
  std::string out;
  for (const ClusterPlan& p : plans) {
    out += fmt::format("{}  created {}  array job {}  merge job {}{}\n", p.name, p.created_utc,
                       p.array_job.empty() ? "-" : p.array_job,
                       p.merge_job.empty() ? "-" : p.merge_job,
                       p.resubmits.empty() ? "" : "  (resubmits failed chunks)");
    out += fmt::format("  {:>4}  {:<14} {:>5} {:>6} {:>7} {:>6}  {:<10} {}\n", "task", "frames",
                       "done", "failed", "pending", "merged", "slurm", "state");
    const auto& rows = status.at(p.name);
    for (std::size_t i = 0; i < p.tasks.size(); ++i) {
      const TaskStatus& s = rows[i];
      out +=
          fmt::format("  {:>4}  {:<14} {:>5} {:>6} {:>7} {:>6}  {:<10} {}{}{}\n", p.tasks[i].index,
                      FrameRanges(p.tasks[i].frames), s.done, s.failed, s.pending, s.merged,
                      s.queue.empty() ? "-" : s.queue, s.state, PendingReason(s),
                      s.resubmitted.empty() ? "" : " (sent again in " + s.resubmitted + ")");
    }
  }
  return out;
}

// The failed chunks not sent again yet, per plan: one new submission each.
// The old submission's Slurm settings with what was given again (e.g. a longer --time for
// chunks that timed out).
SlurmSettings Resettled(SlurmSettings s, const SlurmSettings& given) {
  if (!given.time.empty()) s.time = given.time;
  if (!given.partition.empty()) s.partition = given.partition;
  if (given.cpus_per_task > 0) s.cpus_per_task = given.cpus_per_task;
  s.sbatch_args.insert(s.sbatch_args.end(), given.sbatch_args.begin(), given.sbatch_args.end());
  return s;
}

int ResubmitFailed(const TestRecord& record, Database& db, const std::vector<ClusterPlan>& plans,
                   const std::map<std::string, std::vector<TaskStatus>>& status,
                   const SlurmSettings& given) {
  int submitted = 0;
  for (const ClusterPlan& p : plans) {
    std::vector<std::vector<int>> chunks;  // one task per failed chunk, as before
    ClusterPlan again = NewPlan(record, p.options_json, Resettled(p.slurm, given));
    for (std::size_t i = 0; i < p.tasks.size(); ++i) {
      const TaskStatus& s = status.at(p.name)[i];
      if (s.state != "failed" || !s.resubmitted.empty() || s.not_done.empty()) continue;
      chunks.push_back(s.not_done);
      again.resubmits.push_back(p.name + "/" + std::to_string(p.tasks[i].index));
    }
    if (chunks.empty()) continue;
    SubmitPlan(again, record, db, chunks);
    PrintSubmitted(again);
    ++submitted;
  }
  if (submitted == 0) std::printf("no failed chunks to send again\n");
  return 0;
}

int ShowStatus(const std::string& record_dir, const std::string& results_dir, bool resubmit,
               const SlurmSettings& given) {
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  const std::vector<ClusterPlan> plans = LoadPlans(record);
  if (plans.empty()) {
    std::printf("%s: no cluster submissions (tubescope process --slurm)\n",
                record.results_dir().string().c_str());
    return 0;
  }
  std::string problem;
  const auto queue = AskQueue(plans, problem);
  if (!problem.empty()) {
    std::printf("warning: the queue could not be asked (%s): states from the shards only\n",
                problem.c_str());
  }
  auto db = Database::Open(record.database_path());
  const auto status = PlansStatus(record, *db, plans, queue);
  std::fputs(StatusTable(plans, status).c_str(), stdout);
  const FrameCounts c = RunStore(*db).CountFrames();
  std::printf(
      "record database: %d frames done, %d failed, %d pending (tubescope merge %s folds "
      "in what the shards have)\n",
      c.done, c.failed, c.pending, record_dir.c_str());
  if (!resubmit) return 0;
  if (!problem.empty()) {
    throw Error("--resubmit-failed needs the queue (" + problem +
                "): a task still running would be sent twice");
  }
  return ResubmitFailed(record, *db, plans, status, given);
}

int RunMerge(const std::string& record_dir, const std::string& results_dir) {
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  record.PrepareResults();
  std::vector<fs::path> shards;
  std::vector<std::string> names;
  std::error_code ec;
  const fs::path folder = record.ResultPath("shards");
  if (fs::is_directory(folder, ec)) {
    for (const auto& e : fs::directory_iterator(folder)) {
      if (e.path().extension() == ".db") shards.push_back(e.path());
    }
  }
  std::sort(shards.begin(), shards.end());
  for (const fs::path& s : shards) names.push_back("shards/" + s.filename().string());
  auto db = Database::Open(record.database_path());
  RunStore runs(*db);
  RegisterRecordFrames(record, *db);
  const auto run_id = runs.BeginRun({"merge", SoftwareVersion(), "{}"});
  ShardMergeSummary m;
  std::string field_report;
  try {
    m = MergeShards(*db, shards, names, FileChecksum(record.rig_path()));
    // The fields follow the points through every merged frame, with the newest plan's options.
    const std::vector<ClusterPlan> plans = LoadPlans(record);
    const ProcessOptions o =
        plans.empty() ? ProcessOptions{} : ProcessOptionsFromJson(plans.back().options_json);
    if (o.fields.enabled && runs.CountFrames().done > 0) {
      field_report = FieldReport(ProcessFields(record, *db, run_id, o));
    }
    runs.FinishRun(run_id, RunStatus::kFinished);
  } catch (...) {
    runs.FinishRun(run_id, RunStatus::kFailed);
    throw;
  }
  for (const std::string& line : m.log) std::printf("%s\n", line.c_str());
  std::fputs(field_report.c_str(), stdout);
  const FrameCounts c = runs.CountFrames();
  std::printf(
      "merged %d shards into %s: %d results and %d failures new, %d unchanged since the last "
      "merge, %d kept (newer in the database)\nrecord: %d frames done, %d failed, %d pending\n",
      m.shards, record.database_path().string().c_str(), m.merged, m.failures, m.unchanged,
      m.kept_newer, c.done, c.failed, c.pending);
  return 0;
}

int RunClusterTask(const std::string& plan_file, std::optional<int> task_index) {
  if (!task_index) {  // the array job's own
    const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
    if (!env)
      throw Error("no --task and no $SLURM_ARRAY_TASK_ID: which task of " + plan_file + "?");
    task_index = std::atoi(env);
  }
  const ClusterPlan plan = LoadPlan(plan_file);
  const auto task = std::find_if(plan.tasks.begin(), plan.tasks.end(),
                                 [&](const ClusterTask& t) { return t.index == *task_index; });
  if (task == plan.tasks.end()) {
    throw Error(
        fmt::format("{}: no task {} (it has {})", plan_file, *task_index, plan.tasks.size()));
  }
  const TestRecord record = TestRecord::Open(plan.record, plan.results);
  ProcessOptions o = ProcessOptionsFromJson(plan.options_json);
  o.frame_list = task->frames;
  o.fields.enabled = false;  // a chunk cannot follow points through the test: the merge does
  o.Check(record.rig());
  const fs::path shard = record.ResultPath(task->shard);
  std::error_code ec;
  if (!fs::exists(shard, ec)) {
    throw Error(shard.string() +
                ": the task's shard is missing (the submission made it); send "
                "the chunk again with tubescope status --resubmit-failed");
  }
  auto db = Database::Open(shard, ShardDatabaseOptions());
  std::printf("%s task %d: frames %s into %s\n", plan.name.c_str(), task->index,
              FrameRanges(task->frames).c_str(), shard.string().c_str());
  std::fflush(stdout);  // before the progress lines on stderr, in the task's log
  // scancel and the time limit send SIGTERM: the frames in flight are finished and stored
  const ProcessSummary summary = RunProcessing(record, *db, o);
  if (summary.not_started > 0) return 130;
  return summary.failures.empty() ? 0 : 3;
}

}  // namespace

void AddSlurmOptions(CLI::App& cmd, SlurmSettings& s, const std::string& when) {
  cmd.add_option("--partition", s.partition, when + "the partition (sbatch --partition)");
  cmd.add_option("--time", s.time, when + "each task's time limit (sbatch --time, e.g. 30:00)");
  cmd.add_option("--cpus-per-task", s.cpus_per_task,
                 when + "cores per task (default: 2 per frame at once, 2 x --jobs)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--sbatch-arg", s.sbatch_args,
                 when +
                     "one more argument for every sbatch, as it is (repeatable, e.g. "
                     "--sbatch-arg=--account=lab)")
      ->allow_extra_args(false);
}

void AddRecordArguments(CLI::App& cmd, std::string& record, std::string& results) {
  cmd.add_option("record", record, "Test record folder")->required()->check(CLI::ExistingDirectory);
  cmd.add_option("--results", results, "The record's results folder, if not <record>/results");
}

int SubmitProcess(const std::string& record_dir, const std::string& results_dir,
                  const ProcessOptions& options, const SlurmSettings& slurm) {
  if (const auto why = slurm::Missing()) throw Error("--slurm: " + *why);
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  CheckProcessingInputs(record, options);  // as a local run does, before anything is written
  record.PrepareResults();
  auto db = Database::Open(record.database_path());
  RunStore runs(*db);
  const std::vector<int> todo = FramesToDo(RegisterRecordFrames(record, *db), runs, options);
  if (todo.empty()) {
    std::printf("nothing to submit: every frame in range is done (--force redoes them)\n");
    return 0;
  }
  const auto run_id = runs.BeginRun({"process --slurm", SoftwareVersion(), OptionsJson(options)});
  ClusterPlan plan = NewPlan(record, OptionsJson(options), slurm);
  try {
    SubmitPlan(plan, record, *db, Chunks(todo, slurm.frames_per_task));
    runs.FinishRun(run_id, RunStatus::kFinished);
  } catch (...) {
    runs.FinishRun(run_id, RunStatus::kFailed);
    throw;
  }
  PrintSubmitted(plan);
  return 0;
}

void RegisterMerge(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "merge",
      "Fold the cluster tasks' shard databases (results/shards/*.db) into results/tubescope.db: "
      "idempotent (a rerun merges only what is new); a frame with two results keeps the newer, "
      "and each such case is printed");
  cmd->footer(
      "Run by the merge job of `tubescope process --slurm`; safe to run by hand at any "
      "time. Details: docs/cluster.md");
  auto record = std::make_shared<std::string>();
  auto results = std::make_shared<std::string>();
  AddRecordArguments(*cmd, *record, *results);
  cmd->callback([&action, record, results] {
    action = [record, results] { return RunMerge(*record, *results); };
  });
}

void RegisterStatus(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "status",
      "Show every cluster submission's tasks: frames done / failed / pending in each shard, "
      "merged, and the queue's state (squeue)");
  cmd->footer(
      "A task is failed when it left the queue with frames not done (failed frames, a "
      "killed or timed-out task). Details: docs/cluster.md");
  struct Args {
    std::string record, results;
    bool resubmit = false;
    SlurmSettings given;
  };
  auto a = std::make_shared<Args>();
  AddRecordArguments(*cmd, a->record, a->results);
  cmd->add_flag("--resubmit-failed", a->resubmit,
                "Send the failed chunks' frames that are not done again (a new submission with "
                "the same options, one task per chunk)");
  AddSlurmOptions(*cmd, a->given,
                  "With --resubmit-failed, instead of (for --sbatch-arg: beside) the old "
                  "submission's: ");
  cmd->callback([&action, a] {
    action = [a] { return ShowStatus(a->record, a->results, a->resubmit, a->given); };
  });
}

void RegisterClusterTask(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "cluster-task",
      "Process one chunk of a cluster submission into its shard (run by the array job that "
      "`tubescope process --slurm` submits)");
  cmd->footer(
      "Exit status: 0 every frame done, 3 some frames failed (stored in the shard), 130 "
      "stopped by a signal (the frames in flight finished), 1 error. Details: "
      "docs/cluster.md");
  auto plan = std::make_shared<std::string>();
  auto task = std::make_shared<int>(-1);
  cmd->add_option("plan", *plan, "The submission's plan.json")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--task", *task, "The task's index (default: $SLURM_ARRAY_TASK_ID)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([&action, plan, task] {
    action = [plan, task] {
      return RunClusterTask(*plan, *task >= 0 ? std::optional<int>(*task) : std::nullopt);
    };
  });
}

}  // namespace tubescope::app
