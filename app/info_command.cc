#include <CLI/CLI.hpp>

#include <cstdio>

#include "app/commands.h"
#include "app/summary_format.h"
#include "core/database/record_summary.h"
#include "core/record/test_record.h"

namespace tubescope::app {

void RegisterInfo(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("info",
                                 "Summarize a test record: rig, calibration views, "
                                 "frames, laser readings and database status");
  auto record = std::make_shared<std::string>();
  cmd->add_option("record", *record, "Test record folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->callback([&action, record] {
    action = [record] {
      TestRecord r = TestRecord::Open(*record);
      std::fputs(FormatSummary(r.rig(), Summarize(r)).c_str(), stdout);
      return 0;
    };
  });
}

}  // namespace tubescope::app
