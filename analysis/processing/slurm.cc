#include "analysis/processing/slurm.h"

#include <algorithm>
#include <sstream>

#include "core/util/error.h"
#include "core/util/subprocess.h"

namespace tubescope::slurm {

namespace {

std::string Trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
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

std::map<std::string, std::string> QueueStates(const std::vector<std::string>& job_ids) {
  const ProgramResult r = Run({"squeue", "--noheader", "--array", "--format=%i|%T"});
  if (r.exit_code != 0) {
    throw Error("squeue failed (exit " + std::to_string(r.exit_code) + "): " + Trimmed(r.err));
  }
  std::map<std::string, std::string> states;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto bar = line.find('|');
    if (bar == std::string::npos) continue;
    const std::string id = line.substr(0, bar);
    const std::string job = id.substr(0, id.find('_'));
    if (std::find(job_ids.begin(), job_ids.end(), job) == job_ids.end()) continue;
    states[id] = Trimmed(line.substr(bar + 1));
  }
  return states;
}

std::string TaskId(const std::string& array_job, int task) {
  return array_job + "_" + std::to_string(task);
}

}  // namespace tubescope::slurm
