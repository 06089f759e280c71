#include <CLI/CLI.hpp>

#include <cstdio>

#include "acquisition/sim/simulate_record.h"
#include "app/commands.h"
#include "app/progress_bar.h"

namespace tubescope::app {

void RegisterSimulate(CLI::App& app, Action& action) {
  std::string presets;
  for (const std::string& n : sim::PresetNames()) presets += (presets.empty() ? "" : ", ") + n;
  auto* cmd = app.add_subcommand(
      "simulate",
      "Render a synthetic test record (4 cameras, calibration views, frames, laser "
      "readings) with its ground truth in a separate folder. Presets: " +
          presets + " (docs/simulator.md).");
  struct Args {
    std::string out, preset = "default", truth;
    int frames = -1;
    unsigned long long seed = 1;
    int views = -1;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--out", a->out, "Record folder to create (must not exist or be empty)")
      ->required();
  cmd->add_option("--preset", a->preset, "Scene preset")->capture_default_str();
  cmd->add_option("--frames", a->frames, "Number of frames (default: the preset's)");
  cmd->add_option("--views", a->views, "Stereo calibration views per pair (default: the preset's)");
  cmd->add_option("--seed", a->seed, "Random seed; same seed, same bytes")->capture_default_str();
  cmd->add_option("--truth", a->truth, "Ground-truth folder (default <record>/../<name>.truth)");
  cmd->callback([&action, a] {
    action = [a] {
      sim::SimConfig config = sim::Preset(a->preset, a->seed, a->frames);
      if (a->views > 0) config.views_per_pair = a->views;
      const std::filesystem::path truth =
          a->truth.empty() ? sim::DefaultTruthDir(a->out) : std::filesystem::path(a->truth);
      std::fputs(sim::DescribePreset(config).c_str(), stdout);
      std::fflush(stdout);
      const sim::SimulateResult r = sim::SimulateRecord(config, a->out, truth, MakeProgressBar());
      std::printf(
          "wrote %d images (%.0f Mpixel) in %.1f s (%.1f Mpixel/s)\nrecord: %s\ntruth:  %s\n",
          r.images, r.megapixels, r.seconds, r.megapixels / r.seconds, a->out.c_str(),
          truth.c_str());
      return 0;
    };
  });
}

}  // namespace tubescope::app
