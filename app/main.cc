// The `tubescope` command: parses arguments, dispatches to a subcommand, maps failures to
// exit codes (0 ok, 1 runtime failure, 2 usage error: arguments or option values) and prints
// errors on one line.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "app/commands.h"
#include "core/util/error.h"
#include "core/util/log.h"
#include "core/util/memory.h"
#include "core/util/options.h"
#include "core/util/version.h"

namespace {

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tubescope;
  KeepFreedMemoryForReuse();
  CLI::App cli{
      "TubeScope: stereo reconstruction and diameter measurement of tubular test "
      "specimens under load.",
      "tubescope"};
  cli.set_version_flag("--version", "tubescope " + SoftwareVersion());
  cli.require_subcommand(0, 1);
  bool verbose = false, quiet = false;
  cli.add_flag("-v,--verbose", verbose, "Log debug messages");
  cli.add_flag("-q,--quiet", quiet, "Log warnings and errors only");

  app::Action action;
  app::RegisterInfo(cli, action);
  app::RegisterDemo(cli, action);
  app::RegisterSimulate(cli, action);
  app::RegisterCalibrate(cli, action);
  app::RegisterProcess(cli, action);
  app::RegisterExport(cli, action);
  app::RegisterReport(cli, action);
  app::RegisterView(cli, action);
  app::RegisterAcquire(cli, action);
  app::RegisterFakeCameras(cli, action);
  app::RegisterConsole(cli, action);
  app::RegisterRegister(cli, action);
  app::RegisterRegisterViews(cli, action);
  app::RegisterLoadHistory(cli, action);
  app::RegisterTrainStagger(cli, action);
  app::RegisterMerge(cli, action);
  app::RegisterStatus(cli, action);
  app::RegisterClusterTask(cli, action);
  app::RegisterNoiseFloor(cli, action);
  app::RegisterMeasurementReport(cli, action);
  app::RegisterGaugeLog(cli, action);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
    std::fprintf(stderr, "tubescope: usage error: %s\n", OneLine(e.what()).c_str());
    std::fprintf(stderr, "Run 'tubescope --help' (or 'tubescope <command> --help') for usage.\n");
    return 2;
  }
  log::SetLevel(verbose ? log::Level::kDebug : quiet ? log::Level::kWarn : log::Level::kInfo);
  if (!action) {
    std::fprintf(stderr, "tubescope: usage error: no command given\n%s", cli.help().c_str());
    return 2;
  }
  try {
    return action();
  } catch (const OptionError& e) {  // a bad option value, found before anything was touched
    std::fprintf(stderr, "tubescope: usage error: %s\n", OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tubescope: error: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}
