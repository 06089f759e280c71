#include "core/record/gauge_log.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/record/load_history.h"
#include "core/record/log_table.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Each column that is a strain channel, with its factor to mm/mm.
std::vector<std::pair<std::size_t, double>> Channels(const LogTable& t, std::size_t time,
                                                     const GaugeLogColumns& want,
                                                     const std::filesystem::path& file) {
  std::optional<double> fallback;
  if (!want.default_unit.empty()) {
    fallback = UnitFactor("strain", want.default_unit);
    if (!fallback) {
      throw InputError(file, "",
                       fmt::format("--unit '{}': not a strain unit (expected µε, ue, "
                                   "microstrain, µm/m, mm/mm, m/m or %)",
                                   want.default_unit));
    }
  }
  std::vector<std::pair<std::size_t, double>> out;
  for (std::size_t k = 0; k < t.names.size(); ++k) {
    if (k == time) continue;
    if (t.units[k].empty()) {
      if (fallback) out.emplace_back(k, *fallback);
    } else if (const auto f = UnitFactor("strain", t.units[k])) {
      out.emplace_back(k, *f);
    }
  }
  if (out.empty()) {
    throw InputError(file, t.lines[t.header].number,
                     "no strain channel found: expected columns in µε or mm/mm (a units row, or "
                     "'SG1 (µε)' in the header), or give the unit of those without one (--unit)");
  }
  return out;
}

}  // namespace

GaugeLog ReadGaugeLog(const std::filesystem::path& file, const GaugeLogColumns& want) {
  const LogTable t = ReadLogTable(file, false, "gauge log", "time, then each gauge's strain");
  const int header_line = t.lines[t.header].number;
  const std::size_t time =
      PickLogColumn(t.names, want.time, {"time"}, "time", "--time", true, file, header_line);
  double time_factor = 1.;
  if (!t.units[time].empty()) {
    const auto f = UnitFactor("time", t.units[time]);
    if (!f) {
      throw InputError(file, header_line,
                       fmt::format("column '{}': unknown time unit '{}' (expected s, ms, min or h)",
                                   t.names[time], t.units[time]));
    }
    time_factor = *f;
  }
  GaugeLog log;
  log.source = file.filename().string();
  log.layout = t.layout;
  log.title = t.title;
  log.time_column = t.names[time], log.time_unit = t.units[time];
  const auto channels = Channels(t, time, want, file);
  for (const auto& [k, f] : channels) log.channels.push_back({t.names[k], t.units[k], {}});
  for (std::size_t i = t.data; i < t.lines.size(); ++i) {
    const auto cells = SplitLogLine(t.lines[i].text, t.delim);
    if (cells.size() < 2) continue;  // blank
    double v = 0.;
    ParseLogNumber(cells[time], t.decimal, &v);
    if (!log.time_s.empty() && v * time_factor < log.time_s.back()) {
      throw InputError(file, t.lines[i].number,
                       fmt::format("time goes backwards ({} in column '{}'): expected one test "
                                   "run in time order",
                                   cells[time], t.names[time]));
    }
    log.time_s.push_back(v * time_factor);
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const bool ok = ParseLogNumber(cells[channels[c].first], t.decimal, &v);
      log.channels[c].strain.push_back(ok ? v * channels[c].second : kNaN);
    }
  }
  return log;
}

double ChannelAt(const GaugeLog& log, std::size_t channel, double t_camera_s, double offset_s) {
  const double t = t_camera_s - offset_s;
  const std::vector<double>& ts = log.time_s;
  if (ts.empty() || t < ts.front() || t > ts.back()) return kNaN;
  const auto it = std::lower_bound(ts.begin(), ts.end(), t);
  const std::size_t b = static_cast<std::size_t>(it - ts.begin());
  const std::vector<double>& s = log.channels.at(channel).strain;
  if (b == 0 || ts[b] == t) return s[b];
  const double w = (t - ts[b - 1]) / (ts[b] - ts[b - 1]);
  return s[b - 1] + w * (s[b] - s[b - 1]);
}

}  // namespace tubescope
