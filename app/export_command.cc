#include <CLI/CLI.hpp>

#include <cstdio>

#include <fmt/core.h>

#include "app/commands.h"
#include "app/progress_bar.h"
#include "core/error.h"
#include "core/load_history_store.h"
#include "core/run_store.h"
#include "core/test_record.h"
#include "reports/csv_export.h"
#include "reports/frame_meshes.h"
#include "reports/frames_export.h"
#include "reports/mesh_export.h"

namespace tubescope::app {

void RegisterExport(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "export",
      "Export the processed frames for other tools: the measured diameters as CSV (one row "
      "per frame and section; columns in docs/analysis.md) and/or every frame's mesh as VTK "
      ".vtp with the radial deviation, which ParaView opens (docs/reports.md)");
  struct Args {
    std::string record, results, csv, vtp, frames_csv;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("record", a->record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results, "Results folder used instead of <record>/results");
  cmd->add_option("--csv", a->csv, "CSV file to write");
  cmd->add_option("--vtp", a->vtp,
                  "Folder for NNNNNN.vtp meshes (first frame's specimen frame, deviation_mm "
                  "from its cylinder)");
  cmd->add_option("--frames-csv", a->frames_csv,
                  "CSV with one row per frame: its load, displacement, drift ratio, cycle and "
                  "half-cycle from the imported loading history (tubescope load-history import) "
                  "and every pair's stagger (docs/load-history.md)");
  cmd->callback([&action, a] {
    if (a->csv.empty() && a->vtp.empty() && a->frames_csv.empty()) {
      throw CLI::ValidationError("export", "give --csv FILE, --frames-csv FILE and/or --vtp DIR");
    }
    action = [a] { return RunExport(a->record, a->results, a->csv, a->vtp, a->frames_csv); };
  });
}

int RunExport(const std::string& record_dir, const std::string& results_dir, const std::string& csv,
              const std::string& vtp_dir, const std::string& frames_csv) {
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  const DatabaseStatus status = Database::Inspect(record.database_path());
  if (!status.exists) {
    throw Error(record.database_path().string() + ": no database; run `tubescope process " +
                record_dir + "` first");
  }
  auto db = Database::Open(record.database_path());
  if (!csv.empty()) {
    const int rows = WriteExportCsv(record, *db, csv);
    std::printf("wrote %s: %d rows (%d frames done)\n", csv.c_str(), rows,
                RunStore(*db).CountFrames().done);
  }
  if (!frames_csv.empty()) {
    const int rows = WriteFramesCsv(record, *db, frames_csv);
    std::printf("wrote %s: %d frames%s\n", frames_csv.c_str(), rows,
                LoadHistoryStore(*db).Load() ? ""
                                             : " (no loading history imported: its columns are "
                                               "empty; tubescope load-history import)");
  }
  if (!vtp_dir.empty()) {
    const FrameMeshes meshes(record, *db);
    if (meshes.empty()) throw Error(record_dir + ": no processed frame has a mesh to export");
    const auto progress = MakeProgressBar();
    const std::size_t n = meshes.frames().size();
    for (std::size_t i = 0; i < n; ++i) {
      const int frame = meshes.frames()[i].frame;
      SaveVtp(meshes.Load(i), std::filesystem::path(vtp_dir) / fmt::format("{:06d}.vtp", frame));
      Report(progress, {"export", i + 1, n, fmt::format("frame {}", frame)});
    }
    std::printf("wrote %zu meshes to %s\n", n, vtp_dir.c_str());
  }
  return 0;
}

}  // namespace tubescope::app
