#include <CLI/CLI.hpp>

#include <cstdio>

#include <fmt/core.h>

#include "analysis/results/field_store.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "core/database/load_history_store.h"
#include "core/database/run_store.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "reports/csv_export.h"
#include "reports/field_export.h"
#include "reports/frame_meshes.h"
#include "reports/frames_export.h"
#include "reports/gauge_export.h"
#include "reports/mesh_export.h"

namespace tubescope::app {
namespace fs = std::filesystem;

void RegisterExport(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "export",
      "Export the processed frames for other tools: the measured diameters as CSV (one row "
      "per frame and section; columns in docs/analysis.md) and/or every frame's mesh as VTK "
      ".vtp with the radial deviation, which ParaView opens (docs/reports.md)");
  struct Args {
    std::string record, results;
    ExportPaths out;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("record", a->record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results, "Results folder used instead of <record>/results");
  cmd->add_option("--csv", a->out.csv, "CSV file to write");
  cmd->add_option("--vtp", a->out.vtp_dir,
                  "Folder for NNNNNN.vtp meshes (first frame's specimen frame, deviation_mm "
                  "from its cylinder) with meshes.pvd, and, where the record has fields, "
                  "fields_NNNNNN.vtp (the material points with their displacement and strain) "
                  "with fields.pvd: ParaView plays either as the test");
  cmd->add_option("--strain-csv", a->out.strain_csv,
                  "CSV of the displacement and strain fields: one row per frame and material "
                  "point (columns in docs/tracking.md)");
  cmd->add_option("--fields-h5", a->out.fields_h5,
                  "HDF5 file of the fields: a group per frame, a dataset per column (h5py, "
                  "MATLAB h5read; layout in docs/record-format.md)");
  cmd->add_option("--gauge", a->out.gauges,
                  "A virtual strain gauge, NAME:HEIGHT_MM:ANGLE_DEG:hoop|axial:LENGTH_MM (the "
                  "material line of that length centred there at the reference frame, angle "
                  "from X towards Z as --strain-csv's); repeat for more")
      ->take_all();
  cmd->add_option("--extensometer", a->out.extensometers,
                  "A virtual extensometer, NAME:HEIGHT1_MM:ANGLE1_DEG:HEIGHT2_MM:ANGLE2_DEG (two "
                  "material points at the reference frame; one angle twice: along a generator); "
                  "repeat for more")
      ->take_all();
  cmd->add_option("--gauges-csv", a->out.gauges_csv,
                  "CSV of the virtual instruments' readings, rig.yaml's gauges: and "
                  "extensometers: and those given here: one row per frame (a gauge's "
                  "engineering strain mm/mm, an extensometer's change of length mm and strain, "
                  "their sigmas, the points fitted, why one has no value; docs/tracking.md)");
  cmd->add_option("--frames-csv", a->out.frames_csv,
                  "CSV with one row per frame: its load, displacement, drift ratio, cycle and "
                  "half-cycle from the imported loading history (tubescope load-history import) "
                  ", the bulge amplitude about the local axis with its height, angle and noise "
                  "band, the onset of local buckling, every section's diameter and every "
                  "pair's stagger (docs/load-history.md)");
  cmd->add_option("--cycles-csv", a->out.cycles_csv,
                  "CSV with one row per cycle of the imported loading history: peak "
                  "displacements and loads, each section's peak diameter change and residual "
                  "at zero load, the largest bulge, the onset cycle (docs/load-history.md)");
  cmd->add_option("--bulge-k", a->out.bulge_k,
                  "The bulge's noise band in robust sigmas above the baseline (the first "
                  "cycle's amplitudes): beyond it on two measured frames in a row is the onset")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([&action, a] {
    const ExportPaths& o = a->out;
    if (o.csv.empty() && o.vtp_dir.empty() && o.frames_csv.empty() && o.cycles_csv.empty() &&
        o.strain_csv.empty() && o.fields_h5.empty() && o.gauges_csv.empty()) {
      throw CLI::ValidationError("export",
                                 "give --csv FILE, --frames-csv FILE, --cycles-csv FILE, "
                                 "--strain-csv FILE, --fields-h5 FILE, --gauges-csv FILE "
                                 "and/or --vtp DIR");
    }
    if (o.gauges_csv.empty() && !(o.gauges.empty() && o.extensometers.empty())) {
      throw CLI::ValidationError("export",
                                 "--gauge and --extensometer are written by --gauges-csv FILE");
    }
    action = [a] { return RunExport(a->record, a->results, a->out); };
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
    std::printf(
        "no bulge onset: no two measured frames in a row beyond the noise band "
        "(baseline %.3f mm of %d frames, %g robust sigmas)\n",
        table.bulge.band.baseline_mm, table.bulge.band.baseline_frames, bulge_k);
  }
}

}  // namespace

namespace {

bool HasFields(Database& db) { return !FieldStore(db).Frames().empty(); }

// Every done frame's mesh as .vtp, with a .pvd of them.
void ExportMeshes(const TestRecord& record, Database& db, const fs::path& dir) {
  const FrameMeshes meshes(record, db);
  if (meshes.empty()) {
    if (!HasFields(db)) {
      throw Error(record.root().string() + ": no processed frame has a mesh or a field to export");
    }
    std::printf("no meshes to export (processed with --no-mesh-files): the fields only\n");
    return;
  }
  const auto progress = MakeProgressBar();
  const std::size_t n = meshes.frames().size();
  std::vector<std::pair<double, std::string>> datasets;
  for (std::size_t i = 0; i < n; ++i) {
    const int frame = meshes.frames()[i].frame;
    const std::string name = fmt::format("{:06d}.vtp", frame);
    SaveVtp(meshes.Load(i), dir / name);
    datasets.emplace_back(meshes.frames()[i].timestamp_s, name);
    Report(progress, {"export", i + 1, n, fmt::format("frame {}", frame)});
  }
  SavePvd(dir / "meshes.pvd", datasets);
  std::printf("wrote %zu meshes to %s (meshes.pvd)\n", n, dir.c_str());
}

// Each instrument's reading at the last frame, or why it has none.
void PrintLast(const VirtualInstruments& in, const GaugesWritten& w) {
  for (std::size_t k = 0; k < in.gauges.size(); ++k) {
    const GaugeReading& r = w.last[k];
    const char* name = in.gauges[k].name.c_str();
    if (r.strain) {
      std::printf("  %s at frame %d: %.0f +- %.0f microstrain (%d points)\n", name, w.last_frame,
                  *r.strain * 1e6, r.sigma * 1e6, r.points);
    } else {
      std::printf("  %s at frame %d: no value, %s\n", name, w.last_frame, r.reason.c_str());
    }
  }
  for (std::size_t k = 0; k < in.extensometers.size(); ++k) {
    const ExtensometerReading& r = w.last_extensometers[k];
    const char* name = in.extensometers[k].name.c_str();
    if (r.change_mm) {
      std::printf("  %s at frame %d: %+.4f +- %.4f mm over %.1f mm (%.0f microstrain)\n", name,
                  w.last_frame, *r.change_mm, r.sigma_mm, r.length_mm,
                  *r.change_mm / r.length_mm * 1e6);
    } else {
      std::printf("  %s at frame %d: no value, %s\n", name, w.last_frame, r.reason.c_str());
    }
  }
}

// The instruments' CSV (rig.yaml's and the command line's), and each one's last reading.
void ExportGauges(const TestRecord& record, Database& db, const ExportPaths& o) {
  const VirtualInstruments in =
      CollectInstruments(record.rig(), record.rig_path(), o.gauges, o.extensometers);
  if (in.empty()) {
    throw Error(record.rig_path().string() +
                ": no gauges: or extensometers: and none given (--gauge, --extensometer) for "
                "--gauges-csv");
  }
  const GaugesWritten w = WriteGaugesCsv(record, db, in, o.gauges_csv);
  std::printf("wrote %s: %zu gauges and %zu extensometers over %d frames\n", o.gauges_csv.c_str(),
              in.gauges.size(), in.extensometers.size(), w.frames);
  PrintLast(in, w);
}

void ExportFields(const TestRecord& record, Database& db, const ExportPaths& o) {
  if (!o.strain_csv.empty()) {
    const int n = WriteStrainCsv(record, db, o.strain_csv);
    std::printf("wrote %s: the fields of %d frames\n", o.strain_csv.c_str(), n);
  }
  if (!o.fields_h5.empty()) {
    const int n = WriteFieldsH5(record, db, o.fields_h5);
    std::printf("wrote %s: the fields of %d frames\n", o.fields_h5.c_str(), n);
  }
  if (!o.gauges_csv.empty()) ExportGauges(record, db, o);
  if (!o.vtp_dir.empty() && HasFields(db)) {
    const int n = WriteFieldsVtp(record, db, o.vtp_dir);
    std::printf("wrote the fields of %d frames to %s (fields.pvd)\n", n, o.vtp_dir.c_str());
  }
}

}  // namespace

int RunExport(const std::string& record_dir, const std::string& results_dir, const ExportPaths& o) {
  const TestRecord record = TestRecord::Open(record_dir, results_dir);
  const DatabaseStatus status = Database::Inspect(record.database_path());
  if (!status.exists) {
    throw Error(record.database_path().string() + ": no database; run `tubescope process " +
                record_dir + "` first");
  }
  auto db = Database::Open(record.database_path());
  if (!o.csv.empty()) {
    const int rows = WriteExportCsv(record, *db, o.csv);
    std::printf("wrote %s: %d rows (%d frames done)\n", o.csv.c_str(), rows,
                RunStore(*db).CountFrames().done);
  }
  if (!o.frames_csv.empty() || !o.cycles_csv.empty()) {
    ExportCycles(record, *db, o.frames_csv, o.cycles_csv, o.bulge_k);
  }
  if (!o.vtp_dir.empty()) ExportMeshes(record, *db, o.vtp_dir);
  ExportFields(record, *db, o);
  return 0;
}

}  // namespace tubescope::app
