#include "tests/bench/bench_record.h"

#include <cstdio>

#include "acquisition/sim/simulate_record.h"
#include "calibration/record_calibration.h"
#include "core/database/run_store.h"
#include "core/util/version.h"

namespace fs = std::filesystem;

namespace tubescope::bench {

void RenderOnce(const sim::SimConfig& config, const fs::path& dir) {
  if (fs::exists(dir / "record" / "frames" / "index.csv")) return;
  fs::remove_all(dir);
  std::printf("rendering a record (%d frames, seed %llu) into %s ...\n", config.frames,
              static_cast<unsigned long long>(config.seed), dir.c_str());
  std::fflush(stdout);
  sim::SimulateRecord(config, dir / "record", dir / "truth");
}

void CalibrateForBench(const TestRecord& record, Database& db, const std::string& calibration,
                       const fs::path& truth_dir) {
  if (calibration == "true") {
    fs::copy_file(truth_dir / "calibration.yaml", record.calibration_yaml_path());
    return;
  }
  const auto run_id = RunStore(db).BeginRun({"calibrate", SoftwareVersion(), "{}"});
  const CalibrateOptions co;
  const CalibrationSummary run = CalibrateRecord(record, co);
  WriteCalibration(record, run, co, db, run_id);
  RunStore(db).FinishRun(run_id, RunStatus::kFinished);
  std::printf("calibration: verdict %s\n", ToString(run.verdict).c_str());
}

}  // namespace tubescope::bench
