#include <CLI/CLI.hpp>

#include <cstdio>

#include <fmt/core.h>

#include "app/commands.h"
#include "app/progress_bar.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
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
    std::string record, results, csv, vtp, frames_csv, cycles_csv;
    double bulge_k = LocalBulgeOptions{}.noise_k;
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
                  ", the bulge amplitude about the local axis with its height, angle and noise "
                  "band, the onset of local buckling, every section's diameter and every "
                  "pair's stagger (docs/load-history.md)");
  cmd->add_option("--cycles-csv", a->cycles_csv,
                  "CSV with one row per cycle of the imported loading history: peak "
                  "displacements and loads, each section's peak diameter change and residual "
                  "at zero load, the largest bulge, the onset cycle (docs/load-history.md)");
  cmd->add_option("--bulge-k", a->bulge_k,
                  "The bulge's noise band in robust sigmas above the baseline (the first "
                  "cycle's amplitudes): beyond it on two measured frames in a row is the onset")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([&action, a] {
    if (a->csv.empty() && a->vtp.empty() && a->frames_csv.empty() && a->cycles_csv.empty()) {
      throw CLI::ValidationError(
          "export", "give --csv FILE, --frames-csv FILE, --cycles-csv FILE and/or --vtp DIR");
    }
    action = [a] {
      return RunExport(a->record, a->results, a->csv, a->vtp, a->frames_csv, a->cycles_csv,
                       a->bulge_k);
    };
  });
}

namespace {

void ExportCycles(const TestRecord& record, Database& db, const std::string& frames_csv,
                  const std::string& cycles_csv, double bulge_k) {
  LocalBulgeOptions bo;
  bo.noise_k = bulge_k;
  const auto progress = MakeProgressBar();
  BulgeHistory bulge = ComputeBulgeHistory(record, db, bo, [&](int done, int total) {
    Report(progress, {"bulge", static_cast<std::size_t>(done), static_cast<std::size_t>(total),
                      "frames measured"});
  });
  const CycleTable table = BuildCycleTable(record, db, std::move(bulge));
  const bool history = LoadHistoryStore(db).Load().has_value();
  const char* no_history =
      " (no loading history imported: its columns are empty; tubescope load-history import)";
  if (!frames_csv.empty()) {
    const int rows = WriteCsvFile(FramesCsv(table), frames_csv);
    std::printf("wrote %s: %d frames%s\n", frames_csv.c_str(), rows, history ? "" : no_history);
  }
  if (!cycles_csv.empty()) {
    const int rows = WriteCsvFile(CyclesCsv(table), cycles_csv);
    std::printf("wrote %s: %d cycles%s\n", cycles_csv.c_str(), rows, history ? "" : no_history);
  }
  if (const FrameRecordRow* o = table.onset) {
    const LocalBulge& b = o->bulge->bulge;
    std::printf("bulge onset: frame %d%s, %.2f mm at %.0f mm, %.0f deg (noise band %.2f mm)\n",
                o->frame, o->load ? fmt::format(", cycle {}", o->load->cycle).c_str() : "",
                b.amplitude_mm, b.height_mm, b.angle_deg, table.bulge.band.Upper(b));
  } else if (table.bulge.band.baseline_frames == 0) {
    std::printf("no bulge onset: too few measured frames for the noise band\n");
  } else {
    std::printf("no bulge onset: no two measured frames in a row beyond the noise band "
                "(baseline %.3f mm of %d frames, %g robust sigmas)\n",
                table.bulge.band.baseline_mm, table.bulge.band.baseline_frames, bulge_k);
  }
}

}  // namespace

int RunExport(const std::string& record_dir, const std::string& results_dir, const std::string& csv,
              const std::string& vtp_dir, const std::string& frames_csv,
              const std::string& cycles_csv, double bulge_k) {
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
  if (!frames_csv.empty() || !cycles_csv.empty()) ExportCycles(record, *db, frames_csv, cycles_csv, bulge_k);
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
