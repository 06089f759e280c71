// Subcommands of `tubescope`. Each RegisterX adds its CLI11 subcommand and, when it is
// chosen, sets `action` to the typed call that does the work (libraries do the work;
// app/ only parses arguments and prints).
#pragma once

#include "analysis/monitoring/local_bulge.h"

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tubescope::app {

// Returns the process exit code (0 ok, 1 runtime failure).
using Action = std::function<int()>;

void RegisterInfo(CLI::App& app, Action& action);
void RegisterSimulate(CLI::App& app, Action& action);
void RegisterDemo(CLI::App& app, Action& action);
void RegisterCalibrate(CLI::App& app, Action& action);
// Runs `tubescope calibrate` on a record (also used by demo); `verdict`, when given, gets the
// run's verdict (0 good, 1 marginal, 2 bad).
int RunCalibrate(const std::string& record, const std::string& results_dir, int* verdict = nullptr);
void RegisterProcess(CLI::App& app, Action& action);
void RegisterExport(CLI::App& app, Action& action);
void RegisterReport(CLI::App& app, Action& action);
void RegisterView(CLI::App& app, Action& action);
void RegisterAcquire(CLI::App& app, Action& action);
void RegisterFakeCameras(CLI::App& app, Action& action);
void RegisterConsole(CLI::App& app, Action& action);
void RegisterRegister(CLI::App& app, Action& action);
void RegisterRegisterViews(CLI::App& app, Action& action);
void RegisterLoadHistory(CLI::App& app, Action& action);
void RegisterTrainStagger(CLI::App& app, Action& action);
void RegisterMerge(CLI::App& app, Action& action);
void RegisterStatus(CLI::App& app, Action& action);
void RegisterClusterTask(CLI::App& app, Action& action);
void RegisterNoiseFloor(CLI::App& app, Action& action);
void RegisterMeasurementReport(CLI::App& app, Action& action);
void RegisterGaugeLog(CLI::App& app, Action& action);
}  // namespace tubescope::app
namespace tubescope {
class Database;
class TestRecord;
struct ProcessOptions;
struct ProcessSummary;
}  // namespace tubescope
namespace tubescope::app {
// The record argument and --results of a command that works on a processed record.
void AddRecordArguments(CLI::App& cmd, std::string& record, std::string& results);
// `tubescope process` / `export` (also used by demo). Process returns 3 when frames failed.
int RunProcess(const std::string& record, const std::string& results_dir,
               const tubescope::ProcessOptions& options);
// What a processing run did: frames, time per stage, failures, warnings (process, cluster-task).
std::string ProcessReport(const tubescope::ProcessSummary& summary);
// One processing run into `db` (the record's database, or a cluster task's shard): its runs
// row with the complete options, progress, a clean stop on SIGINT/SIGTERM (the frames in
// flight finished, the rest pending), the report printed.
tubescope::ProcessSummary RunProcessing(const tubescope::TestRecord& record,
                                        tubescope::Database& db,
                                        const tubescope::ProcessOptions& options);
struct SlurmSettings;
// --partition, --time, --cpus-per-task, --sbatch-arg into `settings`; `when` starts each help.
void AddSlurmOptions(CLI::App& cmd, SlurmSettings& settings, const std::string& when);
// `tubescope process --slurm`: the frames to do sent to Slurm (app/cluster_plan.h).
int SubmitProcess(const std::string& record, const std::string& results_dir,
                  const tubescope::ProcessOptions& options, const SlurmSettings& slurm);
// What `tubescope export` writes (each when its path is set).
struct ExportPaths {
  std::string csv;         // the diameters, one row per frame and section
  std::string vtp_dir;     // meshes NNNNNN.vtp + meshes.pvd; fields_NNNNNN.vtp + fields.pvd
  std::string frames_csv;  // one row per frame
  std::string cycles_csv;  // one row per cycle
  std::string strain_csv;  // the fields, one row per frame and material point
  std::string fields_h5;   // the fields as HDF5
  std::string gauges_csv;  // the virtual gauges and extensometers, one row per frame
  std::vector<std::string> gauges;         // NAME:HEIGHT_MM:ANGLE_DEG:hoop|axial:LENGTH_MM each
  std::vector<std::string> extensometers;  // NAME:HEIGHT1_MM:ANGLE1_DEG:HEIGHT2_MM:ANGLE2_DEG
  double bulge_k = LocalBulgeOptions{}.noise_k;
};
int RunExport(const std::string& record, const std::string& results_dir, const ExportPaths& out);

}  // namespace tubescope::app
