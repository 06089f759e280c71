#include "app/cluster_plan.h"

#include <algorithm>
#include <fstream>
#include <set>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "analysis/processing/slurm.h"
#include "analysis/results/shard_store.h"
#include "core/database/run_store.h"
#include "core/util/atomic_file.h"
#include "core/util/checksum.h"
#include "core/util/error.h"
#include "core/util/options.h"

namespace tubescope::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json ToJson(const ClusterPlan& p) {
  json tasks = json::array();
  for (const ClusterTask& t : p.tasks) {
    tasks.push_back({{"index", t.index}, {"frames", t.frames}, {"shard", t.shard}});
  }
  return {{"name", p.name},
          {"created_utc", p.created_utc},
          {"record", p.record},
          {"results", p.results},
          {"binary", p.binary},
          {"options", json::parse(p.options_json)},
          {"slurm",
           {{"partition", p.slurm.partition},
            {"time", p.slurm.time},
            {"cpus_per_task", p.slurm.cpus_per_task},
            {"frames_per_task", p.slurm.frames_per_task},
            {"sbatch_args", p.slurm.sbatch_args}}},
          {"tasks", tasks},
          {"resubmits", p.resubmits},
          {"array_job", p.array_job},
          {"merge_job", p.merge_job},
          {"report_job", p.report_job}};
}

ClusterPlan FromJson(const json& j) {
  ClusterPlan p;
  j.at("name").get_to(p.name);
  j.at("created_utc").get_to(p.created_utc);
  j.at("record").get_to(p.record);
  j.at("results").get_to(p.results);
  j.at("binary").get_to(p.binary);
  p.options_json = j.at("options").dump();
  const json& s = j.at("slurm");
  s.at("partition").get_to(p.slurm.partition);
  s.at("time").get_to(p.slurm.time);
  s.at("cpus_per_task").get_to(p.slurm.cpus_per_task);
  s.at("frames_per_task").get_to(p.slurm.frames_per_task);
  s.at("sbatch_args").get_to(p.slurm.sbatch_args);
  for (const json& t : j.at("tasks")) {
    ClusterTask task;
    t.at("index").get_to(task.index);
    t.at("frames").get_to(task.frames);
    t.at("shard").get_to(task.shard);
    p.tasks.push_back(std::move(task));
  }
  j.at("resubmits").get_to(p.resubmits);
  j.at("array_job").get_to(p.array_job);
  j.at("merge_job").get_to(p.merge_job);
  j.at("report_job").get_to(p.report_job);
  return p;
}

fs::path PlansFolder(const TestRecord& record) { return record.ResultPath("slurm"); }

void SavePlan(const ClusterPlan& p) {
  WriteTextAtomically(p.folder / "plan.json", ToJson(p).dump(2) + "\n");
}

// A word for the shell, in single quotes.
std::string Quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string TubescopeBinary() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find this program's own path (/proc/self/exe): " + ec.message());
  return self.string();
}

// `tubescope ARGS...` as a line of the scripts.
std::string Command(const ClusterPlan& p, const std::vector<std::string>& args) {
  std::string line = Quoted(p.binary);
  for (const std::string& a : args) line += " " + Quoted(a);
  return line;
}

std::string Script(const ClusterPlan& p, const std::string& what,
                   const std::vector<std::string>& lines) {
  std::string s = "#!/bin/bash\n# TubeScope: " + what + " of " + p.record + ", submission " +
                  p.name + " (docs/cluster.md). Submitted by `tubescope " +
                  (p.resubmits.empty() ? "process --slurm" : "status --resubmit-failed") +
                  "`; the options of every task are in plan.json.\nset -e\n";
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

void WriteScript(const fs::path& file, const std::string& text) {
  WriteTextAtomically(file, text);
  fs::permissions(file, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

// sbatch arguments every job of the plan shares.
std::vector<std::string> CommonArgs(const ClusterPlan& p, const std::string& job_name,
                                    const std::string& output) {
  std::vector<std::string> args = {"--job-name=" + job_name, "--output=" + output};
  if (!p.slurm.partition.empty()) args.push_back("--partition=" + p.slurm.partition);
  args.insert(args.end(), p.slurm.sbatch_args.begin(), p.slurm.sbatch_args.end());
  return args;
}

int FramesAtOnce(const ClusterPlan& p) {
  const json options = json::parse(p.options_json);
  return std::max(1, options.value("jobs", 1));
}

// The CPUs a task asks for checked against the partition's largest node (sinfo) before
// anything is written or queued: a request no node can meet would stay pending for ever. An
// explicit --cpus-per-task above it is refused (OptionError: exit 2); the default (2 per frame
// processed at once) is lowered to the node's CPUs. Unchecked where sinfo cannot tell.
void FitPartition(ClusterPlan& p) {
  const std::optional<slurm::NodeSize> node = slurm::LargestNode(p.slurm.partition);
  if (!node || node->cpus <= 0) return;
  const std::string where = fmt::format("partition {}'s largest node has {} CPUs and {} MB",
                                        node->partition, node->cpus, node->memory_mb);
  if (p.slurm.cpus_per_task > node->cpus) {
    throw OptionError("--cpus-per-task", std::to_string(p.slurm.cpus_per_task),
                      fmt::format("at most {} ({}): no node could run a task; lower "
                                  "--cpus-per-task or choose another --partition",
                                  node->cpus, where));
  }
  if (p.slurm.cpus_per_task == 0 && 2 * FramesAtOnce(p) > node->cpus) {
    p.slurm.cpus_per_task = node->cpus;
    std::printf("cpus per task: %d (%s; 2 per frame at once would ask %d)\n", node->cpus,
                where.c_str(), 2 * FramesAtOnce(p));
  }
}

}  // namespace

ClusterPlan LoadPlan(const fs::path& plan_json) {
  std::ifstream in(plan_json);
  if (!in) throw Error(plan_json.string() + ": cannot read the submission's plan");
  try {
    ClusterPlan p = FromJson(json::parse(in));
    p.folder = plan_json.parent_path();
    return p;
  } catch (const json::exception& e) {
    throw Error(plan_json.string() +
                ": not a plan written by `tubescope process --slurm`: " + e.what());
  }
}

std::vector<ClusterPlan> LoadPlans(const TestRecord& record) {
  std::vector<ClusterPlan> plans;
  std::error_code ec;
  if (!fs::is_directory(PlansFolder(record), ec)) return plans;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(PlansFolder(record))) {
    if (fs::exists(e.path() / "plan.json", ec)) files.push_back(e.path() / "plan.json");
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) plans.push_back(LoadPlan(f));
  return plans;
}

ClusterPlan NewPlan(const TestRecord& record, const std::string& options_json,
                    const SlurmSettings& slurm) {
  ClusterPlan p;
  int n = 1;
  std::error_code ec;
  while (fs::exists(PlansFolder(record) / fmt::format("sub-{:03d}", n), ec)) ++n;
  p.name = fmt::format("sub-{:03d}", n);
  p.folder = PlansFolder(record) / p.name;
  p.created_utc = NowUtc();
  p.record = fs::absolute(record.root()).lexically_normal().string();
  p.results = fs::absolute(record.results_dir()).lexically_normal().string();
  p.binary = TubescopeBinary();
  p.options_json = options_json;
  p.slurm = slurm;
  return p;
}

std::vector<std::vector<int>> Chunks(const std::vector<int>& frames, int per_task) {
  const std::size_t n = static_cast<std::size_t>(std::max(1, per_task));
  std::vector<std::vector<int>> chunks;
  for (std::size_t i = 0; i < frames.size(); i += n) {
    chunks.emplace_back(frames.begin() + i, frames.begin() + std::min(frames.size(), i + n));
  }
  return chunks;
}

void SubmitPlan(ClusterPlan& p, const TestRecord& record, Database& main,
                const std::vector<std::vector<int>>& chunks) {
  for (const std::vector<int>& frames : chunks) {
    ClusterTask t;
    t.index = static_cast<int>(p.tasks.size());
    t.frames = frames;
    t.shard = fmt::format("shards/{}-task-{:03d}.db", p.name, t.index);
    p.tasks.push_back(std::move(t));
  }
  if (p.tasks.empty()) throw Error("internal: a submission without frames");
  FitPartition(p);
  fs::create_directories(p.folder);
  const std::string rig = FileChecksum(record.rig_path());
  for (const ClusterTask& t : p.tasks) {
    CreateShard(main, record.ResultPath(t.shard), p.record, rig);
  }
  SavePlan(p);  // before anything is queued: a task reads it
  const fs::path plan = p.folder / "plan.json";
  const std::string results = p.results;
  WriteScript(p.folder / "task.sbatch",
              Script(p, "one chunk of frames into its shard",
                     {"exec " + Command(p, {"cluster-task", plan.string()}) +
                      " --task \"$SLURM_ARRAY_TASK_ID\""}));
  WriteScript(p.folder / "merge.sbatch",
              Script(p, "the merge of the shards, after every task succeeded",
                     {"exec " + Command(p, {"merge", p.record, "--results", results})}));
  WriteScript(p.folder / "report.sbatch",
              Script(p, "the report of failed tasks (and a merge of what succeeded)",
                     {Command(p, {"merge", p.record, "--results", results}),
                      "exec " + Command(p, {"status", p.record, "--results", results}) + " > " +
                          Quoted((p.folder / "failed-tasks.txt").string())}));

  const std::string job = "tubescope-" + record.root().filename().string() + "-" + p.name;
  std::vector<std::string> array_args = CommonArgs(p, job, (p.folder / "task-%a.out").string());
  array_args.push_back(fmt::format("--array=0-{}", p.tasks.size() - 1));
  array_args.push_back(fmt::format("--cpus-per-task={}", p.slurm.cpus_per_task > 0
                                                             ? p.slurm.cpus_per_task
                                                             : 2 * FramesAtOnce(p)));
  if (!p.slurm.time.empty()) array_args.push_back("--time=" + p.slurm.time);
  p.array_job = slurm::Submit((p.folder / "task.sbatch").string(), array_args);
  SavePlan(p);
  // One name for every merge and report job of the record, and `singleton`: two of them
  // (two submissions finishing together) never write the record's database at once.
  const std::string merge_name = "tubescope-merge-" + record.root().filename().string();
  const auto dependent = [&](const std::string& script, const std::string& log,
                             const std::string& condition) {
    std::vector<std::string> args = CommonArgs(p, merge_name, (p.folder / log).string());
    args.push_back("--dependency=" + condition + ":" + p.array_job + ",singleton");
    args.push_back("--kill-on-invalid-dep=yes");
    return slurm::Submit((p.folder / script).string(), args);
  };
  p.merge_job = dependent("merge.sbatch", "merge.out", "afterok");
  p.report_job = dependent("report.sbatch", "report.out", "afternotok");
  SavePlan(p);
}

std::map<std::string, std::vector<TaskStatus>> PlansStatus(
    const TestRecord& record, Database& db, const std::vector<ClusterPlan>& plans,
    const std::map<std::string, slurm::QueueEntry>& queue) {
  std::map<std::string, std::string> resubmitted;  // "sub-001/1" -> "sub-002"
  for (const ClusterPlan& p : plans) {
    for (const std::string& r : p.resubmits) resubmitted[r] = p.name;
  }
  RunStore runs(db);
  std::map<std::string, std::vector<TaskStatus>> out;
  for (const ClusterPlan& p : plans) {
    for (const ClusterTask& t : p.tasks) {
      TaskStatus s;
      const auto shard = ShardFrameStates(record.ResultPath(t.shard));
      const std::set<int> merged_frames = MergedFrames(db, t.shard);
      for (const int f : t.frames) {
        const auto it = shard.find(f);
        const FrameStatus st = it == shard.end() ? FrameStatus::kPending : it->second;
        ++(st == FrameStatus::kDone ? s.done : st == FrameStatus::kFailed ? s.failed : s.pending);
        s.merged += static_cast<int>(merged_frames.count(f));
        const auto row = runs.Frame(f);
        if (st != FrameStatus::kDone && !(row && row->status == FrameStatus::kDone)) {
          s.not_done.push_back(f);
        }
      }
      if (!p.array_job.empty()) {
        if (const auto q = queue.find(slurm::TaskId(p.array_job, t.index)); q != queue.end()) {
          s.queue = q->second.state;
          s.reason = q->second.reason;
        }
      }
      if (p.array_job.empty()) {
        s.state = "not submitted";
      } else if (!s.queue.empty()) {
        s.state = s.queue == "PENDING" ? "queued" : "running";
      } else {
        s.state = s.failed + s.pending == 0 ? "done" : "failed";
      }
      if (const auto r = resubmitted.find(p.name + "/" + std::to_string(t.index));
          r != resubmitted.end()) {
        s.resubmitted = r->second;
      }
      out[p.name].push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace tubescope::app
