// Subcommands registered with their options now; the work behind each lands with its issue.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.h"

namespace tubescope::app {
namespace {

CLI::App* Planned(CLI::App& app, Action& action, const std::string& name,
                  const std::string& description, const std::string& issue) {
  auto* cmd = app.add_subcommand(name, description);
  cmd->callback([&action, name, issue] {
    action = [name, issue] {
      std::fprintf(stderr,
                   "tubescope: error: '%s' is not available in this build yet (tracked as issue "
                   "%s)\n",
                   name.c_str(), issue.c_str());
      return 1;
    };
  });
  return cmd;
}

}  // namespace

void RegisterPlanned(CLI::App& app, Action& action) {
  // Option storage lives as long as the CLI::App (static: main owns one app per process).
  static std::string s_out, s_rig, s_pair;
  static int s_count = 0;
  static double s_interval = 0;

  auto* acq =
      Planned(app, action, "acquire", "Capture synchronized shots from the rig's cameras", "6");
  acq->add_option("--rig", s_rig, "rig.yaml")->required();
  acq->add_option("--out", s_out, "Record folder")->required();
  acq->add_option("--interval", s_interval, "Seconds between shots (default from rig.yaml)");
  acq->add_option("--count", s_count, "Number of shots (0 = until stopped)");

  auto* mon = Planned(app, action, "monitor",
                      "Acquire (or follow a record) and process each shot as it lands", "6");
  mon->add_option("--rig", s_rig, "rig.yaml")->required();
  mon->add_option("--out", s_out, "Record folder")->required();
  (void)s_pair;
}

}  // namespace tubescope::app
