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

// The queue's state of the jobs' tasks ("12_3" -> "RUNNING", a job without an array: "12"),
// pending arrays expanded; finished jobs are not in the queue. Throws Error with squeue's
// message when the controller cannot be asked.
std::map<std::string, std::string> QueueStates(const std::vector<std::string>& job_ids);

// A task of an array job as squeue names it.
std::string TaskId(const std::string& array_job, int task);

}  // namespace tubescope::slurm
