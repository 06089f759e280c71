#include <CLI/CLI.hpp>

#include <cstdio>

#include "app/commands.h"
#include "app/progress_bar.h"
#include "core/error.h"
#include "core/store.h"
#include "core/test_record.h"
#include "reports/html_report.h"

namespace tubescope::app {

void RegisterReport(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "report",
      "Write the HTML report of a processed record: rig and calibration summary, metrics "
      "against the laser, diameter/stagger/bulge charts, deformation renderings, failed "
      "frames, provenance (docs/reports.md)");
  cmd->footer("Needs an X display for the renderings (e.g. run under xvfb-run).");
  struct Args {
    std::string record, results, out;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("record", a->record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", a->results, "Results folder used instead of <record>/results");
  cmd->add_option("--out", a->out, "Report folder (default <results>/report)");
  cmd->callback([&action, a] {
    action = [a] {
      const TestRecord record = TestRecord::Open(a->record, a->results);
      if (!Store::Inspect(record.database_path()).exists) {
        throw Error(record.database_path().string() + ": no database; run `tubescope process " +
                    a->record + "` first");
      }
      auto store = Store::Open(record.database_path());
      ReportOptions o;
      o.out_dir = a->out;
      const ReportResult r = WriteReport(record, *store, o, MakeProgressBar());
      std::printf("wrote %s (%d images, %d frames done)\n", r.html.c_str(), r.images,
                  r.frames_done);
      return 0;
    };
  });
}

}  // namespace tubescope::app
