// The speed-up of `tubescope process --slurm` (docs/cluster.md): one simulated record
// processed locally (--jobs 1 and 2) and through a single-node Slurm started here (1 task, 2
// tasks, ...), each from submission to the merged database, in the same run; the table also
// says whether every measurement equals the local run's to the last digit.
//   tubescope_cluster_bench [--preset buckling] [--frames 12] [--dir /tmp/tubescope-bench/cluster]
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "acquisition/sim/sim_config.h"
#include "core/database/database.h"
#include "core/database/run_store.h"
#include "tests/bench/bench_record.h"
#include "tests/testing/local_slurm.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

struct Row {
  std::string what;
  fs::path results;
  double seconds = 0.;
  int done = 0;
  double tasks_seconds = 0.;  // Slurm: until the last task left the queue
};

std::vector<std::string> Diameters(const fs::path& results) {
  auto db = Database::Open(results / "tubescope.db");
  Statement st = db->Prepare(
      "SELECT frame || ' ' || height_mm || ' ' || method || ' ' || estimator || ' ' || "
      "printf('%!.17g', diameter_mm) FROM measurements ORDER BY 1");
  std::vector<std::string> rows;
  while (st.Step()) rows.push_back(st.Text(0));
  return rows;
}

fs::path FreshResults(const fs::path& dir, const std::string& name, const fs::path& truth) {
  const fs::path results = dir / "runs" / name;
  fs::remove_all(results);
  fs::create_directories(results);
  fs::copy_file(truth / "calibration.yaml", results / "calibration.yaml");
  return results;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int Done(const fs::path& results) {
  auto db = Database::Open(results / "tubescope.db");
  return RunStore(*db).CountFrames().done;
}

Row Local(const fs::path& dir, const fs::path& record, const fs::path& truth, int jobs) {
  const fs::path results = FreshResults(dir, fmt::format("local-{}", jobs), truth);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = testing::RunTubescope({"process", record.string(), "--results", results.string(),
                                        "--jobs", std::to_string(jobs)});
  if (r.exit_code != 0) throw std::runtime_error("local process failed: " + r.err);
  return {fmt::format("local, --jobs {}", jobs), results, Seconds(t0), Done(results)};
}

Row Cluster(const fs::path& dir, const fs::path& record, const fs::path& truth,
            const testing::LocalSlurm& slurm, int frames, int tasks, int cpus) {
  const fs::path results = FreshResults(dir, fmt::format("slurm-{}", tasks), truth);
  const int per_task = (frames + tasks - 1) / tasks;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = testing::RunTubescope(
      {"process", record.string(), "--results", results.string(), "--slurm", "--jobs", "1",
       "--frames-per-task", std::to_string(per_task), "--cpus-per-task", std::to_string(cpus)});
  if (r.exit_code != 0) throw std::runtime_error("process --slurm failed: " + r.err);
  std::ifstream in(results / "slurm" / "sub-001" / "plan.json");
  const auto plan = nlohmann::json::parse(in);
  if (!slurm.WaitUntilGone({plan["array_job"]}, 3600)) {
    throw std::runtime_error("the tasks did not finish in an hour:\n" + slurm.Logs());
  }
  const double tasks_s = Seconds(t0);
  if (!slurm.WaitUntilGone({plan["merge_job"], plan["report_job"]}, 600)) {
    throw std::runtime_error("the merge did not finish in 10 min:\n" + slurm.Logs());
  }
  return {fmt::format("slurm, {} task{} x {} cpu, --jobs 1", tasks, tasks > 1 ? "s" : "", cpus),
          results, Seconds(t0), Done(results), tasks_s};
}

int Main(int argc, char** argv) {
  CLI::App app("Local and Slurm processing of one record, timed in the same run");
  std::string preset = "buckling", dir = "/tmp/tubescope-bench/cluster";
  int frames = 12;
  app.add_option("--preset", preset, "Simulator preset")->capture_default_str();
  app.add_option("--frames", frames, "Frames of the record")->capture_default_str();
  app.add_option("--dir", dir, "Where the record is rendered once and the runs go")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (const std::string why = testing::LocalSlurm::Unavailable(); !why.empty()) {
    std::fprintf(stderr, "tubescope_cluster_bench: no Slurm here: %s\n", why.c_str());
    return 1;
  }
  sim::SimConfig config = sim::Preset(preset);
  config.frames = frames;
  config.calibration_images = false;
  bench::RenderOnce(config, dir);
  const fs::path record = fs::path(dir) / "record", truth = fs::path(dir) / "truth";

  std::vector<Row> rows = {Local(dir, record, truth, 1), Local(dir, record, truth, 2)};
  const testing::LocalSlurm slurm(2);
  rows.push_back(Cluster(dir, record, truth, slurm, frames, 1, 2));
  rows.push_back(Cluster(dir, record, truth, slurm, frames, 2, 1));
  rows.push_back(Cluster(dir, record, truth, slurm, frames, 4, 1));
  const auto reference = Diameters(rows[0].results);
  std::printf("%s, %d frames, this machine (%u cores), a single-node Slurm:\n", preset.c_str(),
              frames, std::thread::hardware_concurrency());
  std::printf("%-36s %9s %9s %10s %8s %6s %s\n", "run", "total s", "tasks s", "s / frame",
              "speed-up", "done", "same digits as local --jobs 1");
  for (const Row& r : rows) {
    const std::string tasks = r.tasks_seconds > 0 ? fmt::format("{:.1f}", r.tasks_seconds) : "-";
    std::printf("%-36s %9.1f %9s %10.2f %8.2f %6d %s\n", r.what.c_str(), r.seconds, tasks.c_str(),
                r.seconds / frames, rows[0].seconds / r.seconds, r.done,
                Diameters(r.results) == reference ? "yes" : "NO");
  }
  return 0;
}

}  // namespace
}  // namespace tubescope

int main(int argc, char** argv) {
  try {
    return tubescope::Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tubescope_cluster_bench: %s\n", e.what());
    return 1;
  }
}
