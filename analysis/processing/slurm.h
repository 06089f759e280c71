// Slurm's own command-line tools (sbatch, squeue) behind a small interface: a lab's
// cluster is driven through the scheduler it already runs (docs/cluster.md). The
// tools are found on $PATH; SLURM_CONF and the other SLURM_* variables pass through.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tubescope::slurm {

// Why Slurm cannot be used from here ("sbatch not found on $PATH"), or nullopt.
std::optional<std::string> Missing();

// `sbatch --parsable ARGS... SCRIPT`: the job id. Throws Error with sbatch's own message.
std::string Submit(const std::string& script, const std::vector<std::string>& args);

// A task in the queue: its state ("PENDING", "RUNNING", ...) and Slurm's reason ("Resources",
// "Priority", "Dependency", "PartitionConfig", ...; "None" when it has none).
struct QueueEntry {
  std::string state, reason;
};

// The queue's entries of the jobs' tasks ("12_3", a job without an array: "12"), pending
// arrays expanded; finished jobs are not in the queue. Throws Error with squeue's message
// when the controller cannot be asked.
std::map<std::string, QueueEntry> QueueStates(const std::vector<std::string>& job_ids);

// What a pending reason means to the person who submitted, in a few words ("" for one this
// does not know).
std::string ReasonMeaning(const std::string& reason);

// The largest node of a partition, as sinfo reports it.
struct NodeSize {
  std::string partition;  // its name (the default partition's when none was asked for)
  int cpus = 0;
  long memory_mb = 0;
};
// Nullopt when sinfo is not on $PATH, fails, or knows no such partition. `partition` empty:
// the cluster's default partition (the one sinfo marks with '*').
std::optional<NodeSize> LargestNode(const std::string& partition);

// A task of an array job as squeue names it.
std::string TaskId(const std::string& array_job, int task);

}  // namespace tubescope::slurm
