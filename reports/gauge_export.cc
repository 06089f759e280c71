#include "reports/gauge_export.h"

#include <fmt/core.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>

#include "core/database/gauge_log_store.h"
#include "core/database/load_history_store.h"
#include "core/record/load_history.h"
#include "core/util/atomic_file.h"
#include "reports/field_frames.h"

namespace tubescope {
namespace fs = std::filesystem;

namespace {

// Each field frame's place in the imported loading history (none without one).
std::map<int, FrameLoad> Loads(const std::optional<StoredLoadHistory>& stored,
                               const std::vector<FieldFrameRef>& frames) {
  std::map<int, FrameLoad> out;
  if (!stored) return out;
  std::vector<FrameTime> times;
  for (const FieldFrameRef& f : frames) times.push_back({f.frame, f.timestamp_s});
  for (const FrameLoad& l : JoinFrames(stored->history.samples, stored->offset_s, times, 0.)) {
    if (l.in_log) out[l.frame] = l;
  }
  return out;
}

std::string LoadCells(const std::map<int, FrameLoad>& loads, int frame) {
  const auto it = loads.find(frame);
  if (it == loads.end()) return ",,,";
  const FrameLoad& l = it->second;
  return fmt::format(",{},{:.6g},{}", l.load_kN ? fmt::format("{:.6g}", *l.load_kN) : "",
                     l.displacement_mm, l.cycle);
}

// Per gauge, the logger channel of its name (npos: none).
std::vector<std::size_t> ChannelOf(const VirtualInstruments& in,
                                   const std::optional<StoredGaugeLog>& log) {
  std::vector<std::size_t> out(in.gauges.size(), std::string::npos);
  if (!log) return out;
  for (std::size_t g = 0; g < in.gauges.size(); ++g) {
    for (std::size_t c = 0; c < log->log.channels.size(); ++c) {
      if (log->log.channels[c].name == in.gauges[g].name) out[g] = c;
    }
  }
  return out;
}

// The logger's reading at the frame's time and the virtual gauge's difference from it.
std::string LoggerCells(const StoredGaugeLog& log, std::size_t channel, double t,
                        const GaugeReading& r) {
  const double v = ChannelAt(log.log, channel, t, log.offset_s);
  if (!std::isfinite(v)) return ",,";
  return fmt::format(",{:.9g},{}", v, r.strain ? fmt::format("{:.9g}", *r.strain - v) : "");
}

std::string GaugeCells(const GaugeReading& r) {
  if (!r.strain) return fmt::format(",,,{},{}", r.points, r.reason);
  return fmt::format(",{:.9g},{:.3g},{},", *r.strain, r.sigma, r.points);
}

std::string ExtensometerCells(const ExtensometerReading& r) {
  if (!r.change_mm) return fmt::format(",,,,,{},{}", r.points, r.reason);
  return fmt::format(",{:.6g},{:.3g},{:.9g},{:.3g},{},", *r.change_mm, r.sigma_mm,
                     *r.change_mm / r.length_mm, r.sigma_mm / r.length_mm, r.points);
}

}  // namespace

GaugesWritten WriteGaugesCsv(const TestRecord& record, Database& db,
                             const VirtualInstruments& instruments, const fs::path& file) {
  const FieldFrames frames(record, db);
  const auto stored = LoadHistoryStore(db).Load();
  const std::map<int, FrameLoad> loads = Loads(stored, frames.frames());
  const auto logger = GaugeLogStore(db).Load();
  const std::vector<std::size_t> channel = ChannelOf(instruments, logger);
  std::string out = "frame,timestamp_s";
  if (stored) out += ",load_kN,displacement_mm,cycle";
  for (std::size_t g = 0; g < instruments.gauges.size(); ++g) {
    out += fmt::format(",{0},{0}_sigma,{0}_points,{0}_note", instruments.gauges[g].name);
    if (channel[g] != std::string::npos) {
      out += fmt::format(",{0}_logger,{0}_difference", instruments.gauges[g].name);
    }
  }
  for (const ExtensometerSpec& e : instruments.extensometers) {
    out += fmt::format(",{0}_mm,{0}_mm_sigma,{0},{0}_sigma,{0}_points,{0}_note", e.name);
  }
  out += "\n";
  GaugesWritten written;
  for (const FieldFrameRef& f : frames.frames()) {
    const FrameField field = frames.Load(f);
    out += fmt::format("{},{:.6f}", f.frame, f.timestamp_s);
    if (stored) out += LoadCells(loads, f.frame);
    written.last.clear();
    for (std::size_t g = 0; g < instruments.gauges.size(); ++g) {
      written.last.push_back(ReadGauge(instruments.gauges[g], field));
      out += GaugeCells(written.last.back());
      if (channel[g] != std::string::npos) {
        out += LoggerCells(*logger, channel[g], f.timestamp_s, written.last.back());
      }
    }
    written.last_extensometers.clear();
    for (const ExtensometerSpec& e : instruments.extensometers) {
      written.last_extensometers.push_back(ReadExtensometer(e, field));
      out += ExtensometerCells(written.last_extensometers.back());
    }
    out += "\n";
    written.last_frame = f.frame;
  }
  WriteTextAtomically(file, out);
  written.frames = static_cast<int>(frames.frames().size());
  return written;
}

}  // namespace tubescope
