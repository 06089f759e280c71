#include "reports/gauge_export.h"

#include <fmt/core.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>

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
  std::string out = "frame,timestamp_s";
  if (stored) out += ",load_kN,displacement_mm,cycle";
  for (const GaugeSpec& g : instruments.gauges) {
    out += fmt::format(",{0},{0}_sigma,{0}_points,{0}_note", g.name);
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
    for (const GaugeSpec& g : instruments.gauges) {
      written.last.push_back(ReadGauge(g, field));
      out += GaugeCells(written.last.back());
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
