#include "reports/gauge_section.h"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "analysis/fields/virtual_instruments.h"
#include "analysis/results/field_store.h"
#include "core/database/gauge_log_store.h"
#include "core/util/error.h"
#include "core/util/html.h"
#include "reports/chart.h"
#include "reports/field_frames.h"

namespace tubescope {
namespace {

constexpr unsigned char kVirtualRgb[3] = {30, 100, 220};  // blue
constexpr unsigned char kLoggerRgb[3] = {230, 120, 20};   // orange

// The logger channel's samples inside [from, to] of the cameras' clock, at most ~2000 (µε).
ChartSeries LoggerSeries(const StoredGaugeLog& g, std::size_t c, double from, double to) {
  std::vector<double> t, v;
  const std::size_t n = g.log.time_s.size(), step = std::max<std::size_t>(1, n / 2000);
  for (std::size_t i = 0; i < n; i += step) {
    const double tc = g.log.time_s[i] + g.offset_s;
    if (tc < from || tc > to) continue;
    t.push_back(tc);
    v.push_back(1e6 * g.log.channels[c].strain[i]);
  }
  return SeriesOf(g.log.channels[c].name + " (logger)", t, v, kLoggerRgb);
}

// The spread (standard deviation, µε) of a gauge's readings over the stationary frames other
// than the reference; NaN with fewer than 2.
double NoiseFloor(const std::vector<int>& frames, const std::vector<double>& strain,
                  const std::pair<int, int>& stationary, int reference) {
  std::vector<double> v;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (frames[k] >= stationary.first && frames[k] <= stationary.second && frames[k] != reference &&
        std::isfinite(strain[k])) {
      v.push_back(strain[k]);
    }
  }
  if (v.size() < 2) return std::nan("");
  double mean = 0., ss = 0.;
  for (double x : v) mean += x / static_cast<double>(v.size());
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

// One gauge's charts: over time (beside its physical gauge, with its noise floor as a band of
// +-2 `noise` about zero where measured), against the load.
std::string GaugeCharts(const GaugeSpec& gauge, const std::vector<double>& t,
                        const std::vector<double>& strain, const std::vector<double>& load,
                        const std::optional<StoredGaugeLog>& log, double noise,
                        const ChartWriter& chart) {
  std::vector<ChartSeries> series;
  std::string note;
  if (std::isfinite(noise)) {
    note = fmt::format(
        "<p>{}: noise floor {:.0f} µε (the spread of its readings over the "
        "stationary frames).</p>\n",
        HtmlEscape(gauge.name), noise);
    ChartSeries band{fmt::format("noise floor +-2 sigma ({:.0f} µε)", noise),
                     {t.front(), t.back()},
                     {-2. * noise, -2. * noise},
                     {170, 170, 170},
                     ChartStyle::kBand};
    band.y_upper = {2. * noise, 2. * noise};
    series.push_back(band);
  }
  series.push_back(
      SeriesOf(gauge.name + " (virtual)", t, strain, kVirtualRgb, ChartStyle::kMarkers));
  if (log) {
    for (std::size_t c = 0; c < log->log.channels.size(); ++c) {
      if (log->log.channels[c].name != gauge.name) continue;
      series.push_back(LoggerSeries(*log, c, t.front(), t.back()));
      double sum = 0.;
      int n = 0;
      for (std::size_t k = 0; k < t.size(); ++k) {
        const double d = strain[k] - 1e6 * ChannelAt(log->log, c, t[k], log->offset_s);
        if (std::isfinite(d)) sum += d * d, ++n;
      }
      if (n > 0) {
        note += fmt::format(
            "<p>{}: virtual against logger, RMS difference {:.0f} µε over {} "
            "frames.</p>\n",
            HtmlEscape(gauge.name), std::sqrt(sum / n), n);
      }
    }
  }
  std::string stem = "gauge_" + gauge.name;
  for (char& ch : stem) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-') ch = '_';
  }
  std::string out = chart(stem + "_time", series,
                          {gauge.name + " over time", "time (s)", "microstrain", 900, 380});
  if (std::any_of(load.begin(), load.end(), [](double v) { return std::isfinite(v); })) {
    out += chart(
        "gauge_" + gauge.name + "_load", {SeriesOf(gauge.name, load, strain, kVirtualRgb)},
        {gauge.name + " against the load (hysteresis)", "load (kN)", "microstrain", 900, 380});
  }
  return out + note;
}

}  // namespace

std::string GaugeSection(const TestRecord& record, Database& db, const CycleTable& table,
                         const ChartWriter& chart,
                         const std::optional<std::pair<int, int>>& stationary) {
  VirtualInstruments in;
  try {
    in = CollectInstruments(record.rig(), record.rig_path(), {}, {});
  } catch (const Error& e) {
    return "<h2>Virtual gauges</h2>\n<p>" + HtmlEscape(e.what()) + "</p>\n";
  }
  if (in.gauges.empty() || FieldStore(db).Frames().empty()) return "";
  const FieldFrames frames(record, db);
  std::map<int, double> load_of;
  for (const FrameRecordRow& r : table.frames) {
    if (r.load && r.load->in_log && r.load->load_kN) load_of[r.frame] = *r.load->load_kN;
  }
  std::vector<double> t, load;
  std::vector<int> ids;
  std::vector<std::vector<double>> strain(in.gauges.size());
  for (const FieldFrameRef& f : frames.frames()) {
    const FrameField field = frames.Load(f);
    t.push_back(f.timestamp_s);
    ids.push_back(f.frame);
    load.push_back(load_of.count(f.frame) ? load_of.at(f.frame) : std::nan(""));
    for (std::size_t g = 0; g < in.gauges.size(); ++g) {
      const GaugeReading r = ReadGauge(in.gauges[g], field);
      strain[g].push_back(r.strain ? 1e6 * *r.strain : std::nan(""));
    }
  }
  const auto log = GaugeLogStore(db).Load();
  std::string h = fmt::format(
      "<h2>Virtual gauges</h2>\n<p>rig.yaml's {} gauges, read off the fields (a frame where a "
      "gauge's line has too few followed points has no marker){}.</p>\n",
      in.gauges.size(),
      log ? ", each beside the physical gauge of its name (tubescope gauge-log "
            "import, clock offset " +
                fmt::format("{:+.3f} s", log->offset_s) + ")"
          : "");
  const int reference = frames.frames().front().reference_frame;
  for (std::size_t g = 0; g < in.gauges.size(); ++g) {
    const double noise =
        stationary ? NoiseFloor(ids, strain[g], *stationary, reference) : std::nan("");
    h += GaugeCharts(in.gauges[g], t, strain[g], load, log, noise, chart);
  }
  return h;
}

}  // namespace tubescope
