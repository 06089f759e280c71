#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "acquisition/sim/simulate_record.h"
#include "analysis/processing/record_processing.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "calibration/record_calibration.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "reports/display.h"
#include "reports/html_report.h"

namespace tubescope::app {

void RegisterDemo(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "demo",
      "Simulate a short record with the embedded simulated rig (no cameras needed) and "
      "run the pipeline on it: calibrate, process, export, metrics against the laser");
  struct Args {
    std::string out;
    std::string preset = "demo";
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--out", a->out,
                  "Folder for the demo record (default: a new folder under the temp dir)");
  cmd->add_option("--preset", a->preset, "Simulator preset")->capture_default_str();
  cmd->callback([&action, a] {
    action = [a] {
      namespace fs = std::filesystem;
      fs::path record = a->out;
      if (record.empty()) {
        std::string templ = (fs::temp_directory_path() / "tubescope-demo-XXXXXX").string();
        if (!mkdtemp(templ.data())) throw Error("cannot create a temporary folder " + templ);
        record = fs::path(templ) / "record";
      }
      const sim::SimConfig config = sim::Preset(a->preset);
      std::printf("1/3 simulating a %d-frame record (%s)\n%s", config.frames, a->preset.c_str(),
                  sim::DescribePreset(config).c_str());
      std::fflush(stdout);
      const auto r =
          sim::SimulateRecord(config, record, sim::DefaultTruthDir(record), MakeProgressBar());
      std::printf("    %d images in %.1f s (%.1f Mpixel/s)\n", r.images, r.seconds,
                  r.megapixels / r.seconds);
      std::printf("2/4 calibrating both pairs and the world frame\n");
      std::fflush(stdout);
      int verdict = 0;
      RunCalibrate(record.string(), "", &verdict);
      if (verdict != 0) {
        std::printf(
            "    (the demo renders only %d calibration views per pair, to stay quick: the `why` "
            "lines above say which criteria that misses. A real calibration wants at least %d "
            "views per camera, the board over most of each image and tilted in several "
            "directions: `tubescope acquire-calibration`, then `tubescope calibrate`; "
            "docs/calibration.md)\n",
            config.views_per_pair, CalibrateOptions{}.thresholds.views_good);
      }
      std::printf(
          "\n3/4 processing every frame (stereo, stagger correction, cylinder, mesh, "
          "sections)\n");
      std::fflush(stdout);
      ProcessOptions po;
      const int status = RunProcess(record.string(), "", po);
      const TestRecord rec = TestRecord::Open(record);
      const fs::path csv = rec.results_dir() / "diameters.csv";
      std::printf("\n4/4 exporting and reporting\n");
      RunExport(record.string(), "", ExportPaths{.csv = csv.string()});
      if (HaveDisplay()) {
        auto db = Database::Open(rec.database_path());
        const ReportResult rr = WriteReport(rec, *db, {}, MakeProgressBar());
        std::printf("wrote %s (%d images)\n", rr.html.c_str(), rr.images);
      } else {
        std::printf("report skipped: no X display (run `xvfb-run -a tubescope report %s`)\n",
                    record.c_str());
      }
      std::printf("\nRecord: %s\nTruth (simulator): %s\nCalibration report: %s\nMeshes: %s\n",
                  record.c_str(), sim::DefaultTruthDir(record).c_str(),
                  (rec.results_dir() / "calibration" / "report.html").c_str(),
                  (rec.results_dir() / "meshes").c_str());
      return status;
    };
  });
}

}  // namespace tubescope::app
