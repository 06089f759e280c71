// A single-node Slurm on this machine for the cluster tests: munged, slurmctld and
// slurmd started in the foreground as children of the test with a generated slurm.conf
// (loopback only, ports of their own, every file under one folder), SLURM_CONF set for the
// test and the programs it runs, everything stopped at the end. Recipe: ../shared's
// notes/platform.md, docs/testing.md.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tubescope::testing {

class LocalSlurm {
 public:
  // Why no Slurm can run here (its programs not installed, not root), or "" when it can.
  static std::string Unavailable();
  // Starts the daemons with `cpus` CPUs on the node and waits until the node is idle; throws
  // std::runtime_error with the daemons' logs when it does not come up. Their files go to a
  // short folder of their own under /tmp (slurmstepd's socket paths must stay under 108
  // characters), removed at the end.
  explicit LocalSlurm(int cpus);
  ~LocalSlurm();
  LocalSlurm(const LocalSlurm&) = delete;
  LocalSlurm& operator=(const LocalSlurm&) = delete;

  // Waits until none of these jobs is in the queue; false after `timeout_s`.
  bool WaitUntilGone(const std::vector<std::string>& job_ids, double timeout_s) const;
  std::string Logs() const;  // the daemons' log tails, for failure messages

 private:
  void Stop();  // SIGTERM to every daemon, SIGKILL after 5 s
  void Spawn(const std::vector<std::string>& argv, const std::string& log_name);
  std::filesystem::path dir_;
  std::vector<pid_t> pids_;
};

}  // namespace tubescope::testing
