#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>

#include "analysis/fields/noise_floor.h"
#include "analysis/results/field_store.h"
#include "app/commands.h"
#include "app/number_list.h"
#include "core/database/database.h"
#include "core/record/test_record.h"
#include "core/util/error.h"
#include "core/util/options.h"
#include "reports/chart.h"

namespace tubescope::app {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Micro(double x) {
  return std::isfinite(x) ? fmt::format("{:6.0f}", 1e6 * x) : "     -";
}
std::string Mm(double x) { return std::isfinite(x) ? fmt::format("{:7.4f}", x) : "      -"; }

void PrintTable(const NoiseFloor& n) {
  std::printf("noise floor over %zu stationary frames (%d-%d; the reference frame left out)\n",
              n.frames.size(), n.frames.front(), n.frames.back());
  std::printf("%-8s %9s %6s %8s | %7s %7s %7s mm | %6s %6s %6s microstrain\n", "scope", "window",
              "frames", "values", "u_r", "u_t", "u_a", "hoop", "axial", "shear");
  bool no_overlap = false;
  for (const NoiseFloorRow& r : n.rows) {
    if (r.samples == 0) {  // a scope without points (the overlap where the pairs' views part)
      no_overlap = no_overlap || r.scope == "overlap";
      continue;
    }
    const bool stored = r.window_mm == 0.;  // the displacement is the same in every window's row
    const std::string window = r.window_mm > 0. ? fmt::format("{:.0f} mm", r.window_mm)
                                                : fmt::format("{:.1f} mm*", n.stored_window_mm);
    std::printf("%-8s %9s %6d %8ld | %s %s %s    | %s %s %s\n", r.scope.c_str(), window.c_str(),
                r.frames, r.samples, Mm(stored ? r.u_radial_mm : kNaN).c_str(),
                Mm(stored ? r.u_tangential_mm : kNaN).c_str(),
                Mm(stored ? r.u_axial_mm : kNaN).c_str(), Micro(r.e_hoop).c_str(),
                Micro(r.e_axial).c_str(), Micro(r.e_shear).c_str());
  }
  if (no_overlap) std::printf("overlap: no point lies in two pairs' angular ranges\n");
  std::printf(
      "* the stored strain (the run's own windows, their median); the others are the same "
      "points' strain at fixed windows (radius)\n");
}

// The strain's spread (all points) against the fixed windows: resolution against spatial
// resolution, one line per component.
void WritePlot(const NoiseFloor& n, const std::string& file) {
  const char* names[3] = {"hoop", "axial", "shear"};
  const unsigned char colours[3][3] = {{30, 100, 220}, {230, 120, 20}, {20, 160, 60}};
  std::vector<ChartSeries> series(3);
  for (int c = 0; c < 3; ++c) {
    series[c].name = names[c];
    std::copy(colours[c], colours[c] + 3, series[c].rgb);
  }
  for (const NoiseFloorRow& r : n.rows) {
    if (r.scope != "all" || r.window_mm <= 0.) continue;
    const double v[3] = {r.e_hoop, r.e_axial, r.e_shear};
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(v[c])) continue;
      series[c].x.push_back(r.window_mm);
      series[c].y.push_back(1e6 * v[c]);
    }
  }
  std::erase_if(series, [](const ChartSeries& c) { return c.x.empty(); });
  if (series.empty()) throw Error(file + ": no fixed window gave a strain to plot");
  ChartOptions o;
  o.title = fmt::format("Strain noise floor over {} stationary frames", n.frames.size());
  o.x_title = "strain window radius (mm)";
  o.y_title = "spread (microstrain)";
  if (!cv::imwrite(file, RenderChart(series, o))) throw Error(file + ": cannot write the plot");
}

}  // namespace

void RegisterNoiseFloor(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "noise-floor",
      "The measurement resolution from stationary frames (shots taken before loading): the "
      "spread of each displacement and strain component over points and frames, for all "
      "points, each pair and the pairs' overlap, at the run's strain window and at fixed "
      "windows (docs/tracking.md, \"The noise floor\")");
  struct Args {
    std::string record, results, frames, json, plot;
    std::vector<double> windows{15., 20., 30., 40.};
  };
  auto a = std::make_shared<Args>();
  AddRecordArguments(*cmd, a->record, a->results);
  cmd->add_option("--frames", a->frames,
                  "A:B, the stationary frames (each must have a field: `tubescope process`)")
      ->required();
  cmd->add_option("--windows", a->windows, "Fixed strain windows to compare (radius, mm)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Write the figures as JSON to this file");
  cmd->add_option("--plot", a->plot,
                  "Draw the strain's spread against the fixed windows to this PNG (needs a "
                  "display: xvfb-run)");
  cmd->callback([&action, a] {
    action = [a] {
      const auto [first, last] =
          ParseClosedFrameRange(a->frames, "--frames", "the first and last stationary frame");
      const TestRecord record = TestRecord::Open(a->record, a->results);
      auto db = Database::Open(record.database_path());
      std::vector<FrameField> fields;
      for (const FieldFrameRow& r : FieldStore(*db).Frames()) {
        if (r.frame < first || r.frame > last) continue;
        fields.push_back(ReadFieldFile(record.ResultPath(r.path)));
      }
      if (static_cast<int>(fields.size()) != last - first + 1) {
        throw Error(
            fmt::format("{}: {} of frames {}-{} have a field; run `tubescope process` "
                        "on them first",
                        record.root().string(), fields.size(), first, last));
      }
      std::vector<std::string> pairs;
      for (const StereoPair& p : record.rig().pairs) pairs.push_back(p.id);
      const NoiseFloor n = MeasureNoiseFloor(fields, pairs, a->windows);
      PrintTable(n);
      if (!a->json.empty()) {
        std::ofstream out(a->json);
        out << NoiseFloorJson(n);
        if (!out) throw Error(a->json + ": cannot write");
        std::printf("wrote %s\n", a->json.c_str());
      }
      if (!a->plot.empty()) {
        WritePlot(n, a->plot);
        std::printf("wrote %s\n", a->plot.c_str());
      }
      return 0;
    };
  });
}

}  // namespace tubescope::app
