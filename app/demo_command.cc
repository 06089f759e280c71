#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "acquisition/sim/simulate_record.h"
#include "app/commands.h"
#include "app/progress_bar.h"
#include "app/summary_format.h"
#include "core/error.h"
#include "core/record_summary.h"
#include "core/test_record.h"

namespace tubescope::app {

void RegisterDemo(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "demo",
      "Simulate a short record with the embedded simulated rig (no cameras needed) and "
      "run the pipeline on it");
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
      std::printf("2/3 calibrating both pairs and the world frame\n");
      std::fflush(stdout);
      RunCalibrate(record.string(), "");
      std::printf("\n3/3 the record now:\n");
      const TestRecord rec = TestRecord::Open(record);
      std::fputs(FormatSummary(rec.rig(), Summarize(rec)).c_str(), stdout);
      std::printf(
          "\nProcessing (reconstruction, stagger correction, diameters) and the metrics table "
          "are not in this build yet (issue 5).\nRecord: %s\nCalibration report: %s\n",
          record.c_str(), (rec.results_dir() / "calibration" / "report.html").c_str());
      return 0;
    };
  });
}

}  // namespace tubescope::app
