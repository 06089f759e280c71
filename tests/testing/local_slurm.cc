#include "tests/testing/local_slurm.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/util/subprocess.h"
#include "tests/testing/temp_dir.h"

extern char** environ;

namespace tubescope::testing {
namespace fs = std::filesystem;

namespace {

std::string HostName() {
  char name[256] = {};
  gethostname(name, sizeof(name) - 1);
  std::string h = name;
  return h.substr(0, h.find('.'));
}

std::string Tail(const fs::path& file, std::size_t bytes = 1500) {
  const std::string all = ReadFile(file);
  return all.size() > bytes ? all.substr(all.size() - bytes) : all;
}

std::string SlurmConf(const fs::path& d, int cpus, int port) {
  const std::string host = HostName();
  std::ostringstream c;
  c << "ClusterName=tubescope-test\n"
    << "SlurmctldHost=" << host << "(127.0.0.1)\n"
    << "SlurmctldPort=" << port << "\nSlurmdPort=" << port + 1 << "\n"
    << "SlurmUser=root\nSlurmdUser=root\n"
    << "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << (d / "munge.sock").string()
    << "\nStateSaveLocation=" << (d / "state").string() << "\n"
    << "SlurmdSpoolDir=" << (d / "spool").string() << "\n"
    << "SlurmctldPidFile=" << (d / "slurmctld.pid").string() << "\n"
    << "SlurmdPidFile=" << (d / "slurmd.pid").string() << "\n"
    << "SlurmctldLogFile=" << (d / "slurmctld.log").string() << "\n"
    << "SlurmdLogFile=" << (d / "slurmd.log").string() << "\n"
    << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nMpiDefault=none\n"
    << "SwitchType=switch/none\nSchedulerType=sched/backfill\nSelectType=select/cons_tres\n"
    << "SelectTypeParameters=CR_Core\nJobAcctGatherType=jobacct_gather/none\n"
    << "AccountingStorageType=accounting_storage/none\nReturnToService=2\n"
    << "SchedulerParameters=sched_interval=1\nMinJobAge=600\n"
    << "NodeName=" << host << " NodeAddr=127.0.0.1 CPUs=" << cpus
    << " RealMemory=2000 State=UNKNOWN\n"
    << "PartitionName=test Nodes=" << host << " Default=YES MaxTime=INFINITE State=UP\n";
  return c.str();
}

}  // namespace

std::string LocalSlurm::Unavailable() {
  for (const char* p : {"munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"}) {
    if (!FindOnPath(p) && !FindOnPath(std::string("/usr/sbin/") + p)) {
      return std::string(p) +
             " is not installed: the Slurm tests need Debian's slurm-wlm and munge "
             "(scripts/install-deps installs them)";
    }
  }
  if (geteuid() != 0) return "the single-node Slurm of the tests runs its daemons as root";
  return "";
}

void LocalSlurm::Spawn(const std::vector<std::string>& argv, const std::string& log_name) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = (dir_ / log_name).string();
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  pids_.push_back(pid);
}

LocalSlurm::LocalSlurm(int cpus) {
  char folder[] = "/tmp/tubescope-slurm-XXXXXX";
  if (!mkdtemp(folder)) throw std::runtime_error("cannot create a folder for the Slurm daemons");
  dir_ = folder;
  for (const char* sub : {"state", "spool"}) fs::create_directories(dir_ / sub);
  const fs::path key = dir_ / "munge.key";
  if (RunProgram({"/usr/sbin/mungekey", "--create", "--keyfile=" + key.string()}) != 0) {
    throw std::runtime_error("mungekey --create failed");
  }
  fs::permissions(key, fs::perms::owner_read);
  const int port = 20000 + static_cast<int>(getpid() % 10000) * 2;
  const fs::path conf = dir_ / "slurm.conf";
  WriteFile(conf, SlurmConf(dir_, cpus, port));
  setenv("SLURM_CONF", conf.c_str(), 1);
  Spawn({"/usr/sbin/munged", "--foreground", "--force", "--socket=" + (dir_ / "munge.sock").string(),
         "--pid-file=" + (dir_ / "munged.pid").string(), "--log-file=" + (dir_ / "munged.log").string(),
         "--seed-file=" + (dir_ / "munged.seed").string(), "--key-file=" + key.string()},
        "munged.out");
  for (int i = 0; i < 100 && !fs::exists(dir_ / "munge.sock"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  Spawn({"/usr/sbin/slurmctld", "-D", "-f", conf.string()}, "slurmctld.out");
  Spawn({"/usr/sbin/slurmd", "-D", "-f", conf.string(), "-N", HostName()}, "slurmd.out");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    const ProgramResult r = RunProgramCaptured({"sinfo", "--noheader", "--format=%T"});
    if (r.exit_code == 0 && r.out.find("idle") != std::string::npos) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const std::string logs = Logs();
  Stop();
  std::error_code ec;
  fs::remove_all(dir_, ec);
  throw std::runtime_error("the single-node Slurm did not come up in 60 s:\n" + logs);
}

LocalSlurm::~LocalSlurm() {
  Stop();
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void LocalSlurm::Stop() {
  for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) kill(*it, SIGTERM);
  for (const pid_t pid : pids_) {
    int status = 0;
    for (int i = 0; i < 100 && waitpid(pid, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
    }
  }
  pids_.clear();
}

bool LocalSlurm::WaitUntilGone(const std::vector<std::string>& job_ids, double timeout_s) const {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
  while (std::chrono::steady_clock::now() < deadline) {
    const ProgramResult r = RunProgramCaptured({"squeue", "--noheader", "--format=%A"});
    bool any = false;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      for (const std::string& id : job_ids) any |= line == id;
    }
    if (r.exit_code == 0 && !any) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return false;
}

std::string LocalSlurm::Logs() const {
  std::string out;
  for (const char* f : {"munged.log", "slurmctld.log", "slurmd.log", "slurmctld.out", "slurmd.out"}) {
    out += std::string("--- ") + f + "\n" + Tail(dir_ / f) + "\n";
  }
  return out;
}

}  // namespace tubescope::testing
