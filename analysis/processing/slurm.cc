#include "analysis/processing/slurm.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "core/util/error.h"
#include "core/util/subprocess.h"

namespace tubescope::slurm {

namespace {

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

// A line's '|'-separated fields, each trimmed.
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, '|');) {
    while (!f.empty() && f.front() == ' ') f.erase(f.begin());
    out.push_back(Trimmed(f));
  }
  return out;
}

ProgramResult Run(const std::vector<std::string>& argv) {
  if (!FindOnPath(argv.front())) {
    throw Error(argv.front() + " not found on $PATH: is this a Slurm submit host?");
  }
  return RunProgramCaptured(argv);
}

}  // namespace

std::optional<std::string> Missing() {
  for (const char* tool : {"sbatch", "squeue"}) {
    if (!FindOnPath(tool)) {
      return std::string(tool) + " not found on $PATH (Slurm's client tools; docs/cluster.md)";
    }
  }
  return std::nullopt;
}

std::string Submit(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back(script);
  const ProgramResult r = Run(argv);
  const std::string out = Trimmed(r.out);
  if (r.exit_code != 0 || out.empty()) {
    throw Error("sbatch " + script + " failed (exit " + std::to_string(r.exit_code) +
                "): " + Trimmed(r.err.empty() ? r.out : r.err));
  }
  return out.substr(0, out.find(';'));  // "12;cluster" on a multi-cluster set-up
}

std::map<std::string, QueueEntry> QueueStates(const std::vector<std::string>& job_ids) {
  const ProgramResult r = Run({"squeue", "--noheader", "--array", "--format=%i|%T|%r"});
  if (r.exit_code != 0) {
    throw Error("squeue failed (exit " + std::to_string(r.exit_code) + "): " + Trimmed(r.err));
  }
  std::map<std::string, QueueEntry> states;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const std::vector<std::string> f = Fields(line);
    if (f.size() < 2) continue;
    const std::string job = f[0].substr(0, f[0].find('_'));
    if (std::find(job_ids.begin(), job_ids.end(), job) == job_ids.end()) continue;
    states[f[0]] = {f[1], f.size() > 2 ? f[2] : "None"};
  }
  return states;
}

std::string ReasonMeaning(const std::string& reason) {
  static const std::map<std::string, std::string> meanings = {
      {"Resources", "waiting for a node with enough free CPUs and memory"},
      {"Priority", "other jobs are ahead of it in the queue"},
      {"Dependency", "waiting for the job it depends on to end"},
      {"DependencyNeverSatisfied", "the job it depends on failed: it will never run (scancel it)"},
      {"PartitionConfig",
       "it asks for more than any node of the partition has (CPUs, memory) or allows: it will "
       "never run; scancel it and submit with less (--cpus-per-task) or to another partition"},
      {"PartitionTimeLimit",
       "its --time is longer than the partition allows: it will never run; scancel it and "
       "submit with a shorter --time"},
      {"PartitionNodeLimit", "it asks for more nodes than the partition allows"},
      {"ReqNodeNotAvail", "the nodes it needs are down, drained or reserved"},
      {"JobArrayTaskLimit", "the array's limit of tasks running at once"},
      {"BeginTime", "it is not to start before its begin time"},
      {"JobHeldUser", "held by its user (scontrol release)"},
      {"JobHeldAdmin", "held by an administrator"},
      {"QOSMaxCpuPerUserLimit", "the quality of service's CPU limit per user is reached"},
      {"AssocGrpCpuLimit", "the account's CPU limit is reached"},
  };
  const auto it = meanings.find(reason);
  return it == meanings.end() ? "" : it->second;
}

std::optional<NodeSize> LargestNode(const std::string& partition) {
  if (!FindOnPath("sinfo")) return std::nullopt;
  const ProgramResult r = RunProgramCaptured({"sinfo", "--noheader", "--format=%P|%c|%m"});
  if (r.exit_code != 0) return std::nullopt;
  std::optional<NodeSize> best;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const std::vector<std::string> f = Fields(line);
    if (f.size() < 3 || f[0].empty()) continue;
    const bool is_default = f[0].back() == '*';
    const std::string name = is_default ? f[0].substr(0, f[0].size() - 1) : f[0];
    if (partition.empty() ? !is_default : name != partition) continue;
    NodeSize n{name, std::atoi(f[1].c_str()), std::atol(f[2].c_str())};  // "3900+" reads 3900
    if (!best || n.cpus > best->cpus) best = n;
  }
  return best;
}

std::string TaskId(const std::string& array_job, int task) {
  return array_job + "_" + std::to_string(task);
}

}  // namespace tubescope::slurm
