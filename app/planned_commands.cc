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
  auto* cal = Planned(app, action, "acquire-calibration",
                      "Capture calibration views live with board detection and coverage", "6");
  cal->add_option("--rig", s_rig, "rig.yaml")->required();
  cal->add_option("--out", s_out, "Record folder")->required();
  cal->add_option("--pair", s_pair, "Stereo pair id, or world")->required();
}

}  // namespace tubescope::app
