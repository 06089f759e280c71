// A record's frames sent to a Slurm cluster (docs/cluster.md). One submission is a
// folder results/slurm/sub-NNN/ holding its plan (plan.json: the options, the chunks of frames,
// each chunk's shard database, the job ids), the sbatch scripts and the jobs' logs. The array
// job runs `tubescope cluster-task` once per chunk, each into its own shard under
// results/shards/; a merge job (afterok) folds the shards into results/tubescope.db, and a
// report job (afternotok) merges what there is and writes failed-tasks.txt.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "analysis/processing/slurm.h"
#include "core/database/database.h"
#include "core/record/test_record.h"

namespace tubescope {
struct ProcessOptions;
}

namespace tubescope::app {

struct SlurmSettings {
  std::string partition;  // empty: the cluster's default partition
  std::string time;       // each task's limit (sbatch --time), empty: the partition's
  int cpus_per_task = 0;  // 0: 2 per frame processed at once (each frame uses 2 threads)
  int frames_per_task = 25;
  std::vector<std::string> sbatch_args;  // passed to every sbatch as they are
};

struct ClusterTask {
  int index = 0;  // SLURM_ARRAY_TASK_ID
  std::vector<int> frames;
  std::string shard;  // inside results/, e.g. shards/sub-001-task-000.db
};

struct ClusterPlan {
  std::string name;  // sub-001, ...
  std::string created_utc;
  std::string record, results, binary;  // absolute paths, as the cluster's nodes see them
  std::string options_json;             // ProcessOptions (every frame of the tasks)
  SlurmSettings slurm;
  std::vector<ClusterTask> tasks;
  std::vector<std::string> resubmits;  // "sub-001/1": the failed chunks this one sends again
  std::string array_job, merge_job, report_job;  // empty until submitted
  std::filesystem::path folder;                  // results/slurm/<name> (not stored)
};

// Every submission of the record, in name order; a plan that cannot be read: Error naming it.
std::vector<ClusterPlan> LoadPlans(const TestRecord& record);
ClusterPlan LoadPlan(const std::filesystem::path& plan_json);

// `frames` in chunks of `per_task` (the last one shorter).
std::vector<std::vector<int>> Chunks(const std::vector<int>& frames, int per_task);

// One task per chunk with its shard: writes the shards (CreateShard), the plan and the
// scripts, submits the array, merge and report jobs and stores their ids in the plan. `main` is the
// record's database (its calibrations go into the shards).
void SubmitPlan(ClusterPlan& plan, const TestRecord& record, Database& main,
                const std::vector<std::vector<int>>& chunks);

// A new plan for `record` with the options of the run (its name the next free one).
ClusterPlan NewPlan(const TestRecord& record, const std::string& options_json,
                    const SlurmSettings& slurm);

// The state of one task: its frames in its shard, the queue's word and what they add up to.
struct TaskStatus {
  int done = 0, failed = 0, pending = 0;
  int merged = 0;             // its frames merged into results/tubescope.db from its shard
  std::string queue;          // squeue's state, empty when it is not in the queue
  std::string reason;         // squeue's reason while it is pending ("Resources", ...)
  std::string state;          // queued, running, done, failed, not submitted
  std::string resubmitted;    // the submission that sent it again, if any
  std::vector<int> not_done;  // its frames not done in the shard nor in the record's database
};

// Every task of every plan (by plan name, then task index). `db`: the record's database;
// `queue` from slurm::QueueStates.
std::map<std::string, std::vector<TaskStatus>> PlansStatus(
    const TestRecord& record, Database& db, const std::vector<ClusterPlan>& plans,
    const std::map<std::string, slurm::QueueEntry>& queue);

}  // namespace tubescope::app
