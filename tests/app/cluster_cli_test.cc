// Cluster processing for real: a single-node Slurm started on this machine (munged, slurmctld,
// slurmd; tests/testing/local_slurm.h), `tubescope process --slurm` submitting a job array of 3
// tasks over a 6-frame simulated record (pair B moved from frame 3), the merge job folding the
// shards in, and the merged database compared with a local run's, value by value (every double to
// its last bit). A failing chunk: the report job, `status` and `--resubmit-failed`. Skipped with
// the reason where Slurm is not installed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/database/database.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "tests/testing/local_slurm.h"
#include "tests/testing/sim_cache.h"
#include "tests/testing/temp_dir.h"

namespace tubescope {
namespace {

namespace fs = std::filesystem;

// Every row of `table` for frames `first`..`last` as text, doubles printed to 17 digits;
// ids, run ids, times and durations left out (they differ between any two runs).
std::vector<std::string> Rows(const Database& db, const std::string& table, int first, int last) {
  std::vector<std::string> columns;
  {
    Statement st = db.Prepare("SELECT name FROM pragma_table_info(?) ORDER BY cid");
    st.Bind(table);
    while (st.Step()) {
      const std::string c = st.Text(0);
      const bool varies = c == "id" || c == "run_id" || c == "retry_failure_run_id" ||
                          c == "seconds" || (c.size() > 4 && c.substr(c.size() - 4) == "_utc");
      if (!varies) columns.push_back(c);
    }
  }
  std::string expr;
  for (const std::string& c : columns) {
    expr += (expr.empty() ? "" : " || '|' || ") +
            ("CASE typeof(" + c + ") WHEN 'real' THEN printf('%!.17g', " + c + ") ELSE quote(" + c +
             ") END");
  }
  const std::string sql =
      "SELECT " + expr + " FROM " + table + " WHERE frame BETWEEN ? AND ? ORDER BY 1";
  Statement st = db.Prepare(sql.c_str());
  st.Bind(first, last);
  std::vector<std::string> rows;
  while (st.Step()) rows.push_back(st.Text(0));
  return rows;
}

// The whitespace-separated words of the line of `text` whose second word is `frames` (a task
// row of `tubescope status`).
std::vector<std::string> TaskRow(const std::string& text, const std::string& frames) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    if (words.size() > 1 && words[1] == frames) return words;
  }
  return {};
}
using Words = std::vector<std::string>;

nlohmann::json Plan(const fs::path& rec, const std::string& name) {
  std::ifstream in(rec / "results" / "slurm" / name / "plan.json");
  return nlohmann::json::parse(in);
}

std::vector<std::string> Jobs(const nlohmann::json& plan) {
  return {plan["array_job"], plan["merge_job"], plan["report_job"]};
}

class ClusterCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = testing::LocalSlurm::Unavailable();
    if (!why.empty()) GTEST_SKIP() << "no Slurm here: " << why;
    slurm_ = std::make_unique<testing::LocalSlurm>(2);
  }
  testing::TempDir dir_;
  std::unique_ptr<testing::LocalSlurm> slurm_;
};

TEST_F(ClusterCli, ThreeTasksMergeIntoTheDatabaseOfALocalRun) {
  const fs::path local = dir_ / "local", cluster = dir_ / "cluster";
  testing::CopySixFrameRecordCalibrated(local);
  testing::CopySixFrameRecordCalibrated(cluster);
  const auto l = testing::RunTubescope({"process", local.string(), "--jobs", "1"});
  ASSERT_EQ(l.exit_code, 0) << l.out << l.err;

  const auto s = testing::RunTubescope({"process", cluster.string(), "--slurm", "--jobs", "1",
                                        "--frames-per-task", "2", "--cpus-per-task", "1"});
  ASSERT_EQ(s.exit_code, 0) << s.out << s.err;
  EXPECT_NE(s.out.find("submitted sub-001: 3 tasks"), std::string::npos) << s.out;
  const auto plan = Plan(cluster, "sub-001");
  ASSERT_TRUE(slurm_->WaitUntilGone(Jobs(plan), 400)) << slurm_->Logs();

  const fs::path sub = cluster / "results" / "slurm" / "sub-001";
  const std::string merge_log = testing::ReadFile(sub / "merge.out");
  EXPECT_NE(merge_log.find("merged 3 shards"), std::string::npos) << merge_log;
  EXPECT_NE(merge_log.find("6 results and 0 failures new"), std::string::npos) << merge_log;
  EXPECT_FALSE(fs::exists(sub / "failed-tasks.txt")) << "the report job ran: a task failed";
  for (int t = 0; t < 3; ++t) {
    EXPECT_TRUE(fs::exists(cluster / "results" / "shards" /
                           ("sub-001-task-00" + std::to_string(t) + ".db")));
    EXPECT_TRUE(fs::exists(sub / ("task-" + std::to_string(t) + ".out")));
  }

  auto a = Database::Open(local / "results" / "tubescope.db");
  auto b = Database::Open(cluster / "results" / "tubescope.db");
  for (const char* table :
       {"frames", "measurements", "stagger", "stagger_estimates", "cylinders", "artifacts"}) {
    const auto ra = Rows(*a, table, 0, 5), rb = Rows(*b, table, 0, 5);
    EXPECT_FALSE(ra.empty()) << table;
    EXPECT_EQ(ra, rb) << table << ": the merged database differs from the local run's";
  }
  EXPECT_EQ(RunStore(*b).CountFrames().done, 6);
  int task_runs = 0;
  for (const RunRow& r : RunStore(*b).Runs()) {
    task_runs += r.info.command.find("process (shards/sub-001-task-") == 0;
  }
  EXPECT_EQ(task_runs, 3) << "every task's run (host, pid, options) is kept";
  for (int f = 0; f < 6; ++f) {
    EXPECT_TRUE(
        fs::exists(cluster / "results" / "meshes" / ("00000" + std::to_string(f) + ".ply")));
  }

  const auto again = testing::RunTubescope({"merge", cluster.string()});
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("0 results and 0 failures new, 6 unchanged"), std::string::npos)
      << again.out;
  const auto status = testing::RunTubescope({"status", cluster.string()});
  ASSERT_EQ(status.exit_code, 0) << status.out << status.err;
  // task, frames, done, failed, pending, merged, queue state, state
  EXPECT_EQ(TaskRow(status.out, "0-1"), (Words{"0", "0-1", "2", "0", "0", "2", "-", "done"}))
      << status.out;
  EXPECT_EQ(TaskRow(status.out, "4-5"), (Words{"2", "4-5", "2", "0", "0", "2", "-", "done"}))
      << status.out;
  EXPECT_EQ(status.out.find("failed\n"), std::string::npos) << status.out;
}

TEST_F(ClusterCli, AFailedChunkIsReportedAndSentAgain) {
  const fs::path rec = dir_ / "rec";
  testing::CopySixFrameRecordCalibrated(rec);
  const fs::path image = TestRecord::Open(rec).Frames().at(2).images.begin()->second;
  const std::string good = testing::ReadFile(image);
  testing::WriteFile(image, "not a PNG");

  const auto s =
      testing::RunTubescope({"process", rec.string(), "--slurm", "--frames", "2:5", "--jobs", "1",
                             "--frames-per-task", "2", "--cpus-per-task", "1"});
  ASSERT_EQ(s.exit_code, 0) << s.out << s.err;
  ASSERT_TRUE(slurm_->WaitUntilGone(Jobs(Plan(rec, "sub-001")), 400)) << slurm_->Logs();
  const fs::path sub = rec / "results" / "slurm" / "sub-001";
  const std::string report = testing::ReadFile(sub / "failed-tasks.txt");
  EXPECT_EQ(TaskRow(report, "2-3"), (Words{"0", "2-3", "1", "1", "0", "1", "-", "failed"}))
      << report;
  EXPECT_EQ(TaskRow(report, "4-5"), (Words{"1", "4-5", "2", "0", "0", "2", "-", "done"})) << report;
  EXPECT_NE(testing::ReadFile(sub / "task-0.out").find("FAILED frame 2"), std::string::npos);
  {
    auto db = Database::Open(rec / "results" / "tubescope.db");
    const auto frame2 = RunStore(*db).Frame(2);
    ASSERT_TRUE(frame2);
    EXPECT_EQ(frame2->status, FrameStatus::kFailed);
    EXPECT_NE(frame2->reason.find("cannot read"), std::string::npos) << frame2->reason;
  }

  testing::WriteFile(image, good);
  const auto r =
      testing::RunTubescope({"status", rec.string(), "--resubmit-failed", "--time", "10:00"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("submitted sub-002: 1 tasks"), std::string::npos) << r.out;
  const auto plan2 = Plan(rec, "sub-002");
  EXPECT_EQ(plan2["tasks"][0]["frames"], nlohmann::json::array({2})) << plan2.dump();
  EXPECT_EQ(plan2["resubmits"], nlohmann::json::array({"sub-001/0"}));
  EXPECT_EQ(plan2["slurm"]["time"], "10:00") << "the time limit given again";
  EXPECT_EQ(plan2["slurm"]["frames_per_task"], 2) << "the rest as before";
  ASSERT_TRUE(slurm_->WaitUntilGone(Jobs(plan2), 400)) << slurm_->Logs();

  auto db = Database::Open(rec / "results" / "tubescope.db");
  EXPECT_EQ(RunStore(*db).Frame(2)->status, FrameStatus::kDone);
  EXPECT_EQ(RunStore(*db).CountFrames().done, 4);
  const auto status = testing::RunTubescope({"status", rec.string()});
  EXPECT_NE(status.out.find("failed (sent again in sub-002)"), std::string::npos) << status.out;
  const auto none = testing::RunTubescope({"status", rec.string(), "--resubmit-failed"});
  EXPECT_NE(none.out.find("no failed chunks to send again"), std::string::npos) << none.out;
}

// The node has 2 CPUs: a task asking for 4 is refused before anything is written or queued,
// naming the partition's largest node; the defaults (2 CPUs per frame at once, --jobs 2)
// are lowered to fit and run; a pending task's reason is shown with what it means.
TEST_F(ClusterCli, ARequestNoNodeCanMeetIsRefusedAndTheDefaultsFit) {
  const fs::path rec = dir_ / "rec";
  testing::CopySixFrameRecordCalibrated(rec);
  const auto big = testing::RunTubescope(
      {"process", rec.string(), "--slurm", "--frames", "0:1", "--cpus-per-task", "4"});
  EXPECT_EQ(big.exit_code, 2) << big.out << big.err;
  EXPECT_NE(big.err.find("--cpus-per-task = 4: expected at most 2 (partition "), std::string::npos)
      << big.err;
  EXPECT_NE(big.err.find("largest node has 2 CPUs"), std::string::npos) << big.err;
  EXPECT_FALSE(fs::exists(rec / "results" / "slurm" / "sub-001")) << "nothing submitted";

  const auto s =
      testing::RunTubescope({"process", rec.string(), "--slurm", "--frames", "0:1", "--jobs", "2"});
  ASSERT_EQ(s.exit_code, 0) << s.out << s.err;
  EXPECT_NE(s.out.find("cpus per task: 2 ("), std::string::npos) << s.out;
  const auto plan = Plan(rec, "sub-001");
  EXPECT_EQ(plan["slurm"]["cpus_per_task"], 2) << plan.dump();
  ASSERT_TRUE(slurm_->WaitUntilGone(Jobs(plan), 400)) << "the default request never ran\n"
                                                      << slurm_->Logs();
  auto db = Database::Open(rec / "results" / "tubescope.db");
  EXPECT_EQ(RunStore(*db).CountFrames().done, 2);

  // A task that may not start for an hour: pending, and status says why.
  const auto later =
      testing::RunTubescope({"process", rec.string(), "--slurm", "--frames", "2:2",
                             "--cpus-per-task", "1", "--sbatch-arg=--begin=now+3600"});
  ASSERT_EQ(later.exit_code, 0) << later.out << later.err;
  // The controller gives a new job its reason at its next scheduling pass: asked until then.
  const std::string expected =
      "PENDING    queued (Slurm: BeginTime: it is not to start before its begin time)";
  testing::CommandResult status;
  for (int tries = 0; tries < 60; ++tries) {
    status = testing::RunTubescope({"status", rec.string()});
    if (status.out.find(expected) != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  EXPECT_NE(status.out.find(expected), std::string::npos) << status.out;
}

// Without a cluster: each mistake named on one line, nothing submitted or merged.
TEST(ClusterCliErrors, NoSlurmABadPlanAndNothingToMergeAreSaidPlainly) {
  testing::TempDir dir;
  const fs::path rec = dir / "rec";
  testing::CopyThreeFrameRecordCalibrated(rec);
  const std::string path = getenv("PATH") ? getenv("PATH") : "";
  setenv("PATH", (dir / "empty").c_str(), 1);  // no sbatch on it
  const auto no_slurm = testing::RunTubescope({"process", rec.string(), "--slurm"});
  setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(no_slurm.exit_code, 1);
  EXPECT_NE(no_slurm.err.find("--slurm: sbatch not found on $PATH"), std::string::npos)
      << no_slurm.err;
  EXPECT_FALSE(fs::exists(rec / "results" / "slurm"));

  testing::WriteFile(dir / "plan.json", "{\"name\": 3}");
  const auto bad =
      testing::RunTubescope({"cluster-task", (dir / "plan.json").string(), "--task", "0"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("plan.json: not a plan written by `tubescope process --slurm`"),
            std::string::npos)
      << bad.err;

  const auto merge = testing::RunTubescope({"merge", rec.string()});
  EXPECT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_NE(merge.out.find("merged 0 shards"), std::string::npos) << merge.out;
  const auto status = testing::RunTubescope({"status", rec.string()});
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("no cluster submissions"), std::string::npos) << status.out;
}

}  // namespace
}  // namespace tubescope
