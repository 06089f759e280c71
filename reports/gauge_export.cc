#include "reports/gauge_export.h"

#include <fmt/core.h>

#include <cmath>
#include <map>
#include <string>

#include "core/database/load_history_store.h"
#include "core/record/load_history.h"
#include "core/util/atomic_file.h"
#include "reports/field_frames.h"

namespace tubescope {
namespace fs = std::filesystem;

namespace {

// Each field frame's place in the imported loading history (none without one).
std::map<int, FrameLoad> Loads(Database& db, const std::vector<FieldFrameRef>& frames) {
  std::map<int, FrameLoad> out;
  const auto stored = LoadHistoryStore(db).Load();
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

}  // namespace

int WriteGaugesCsv(const TestRecord& record, Database& db, const std::vector<GaugeSpec>& gauges,
                   const fs::path& file) {
  const FieldFrames frames(record, db);
  const std::map<int, FrameLoad> loads = Loads(db, frames.frames());
  const bool history = LoadHistoryStore(db).Load().has_value();
  std::string out = "frame,timestamp_s";
  if (history) out += ",load_kN,displacement_mm,cycle";
  for (const GaugeSpec& g : gauges) {
    out += fmt::format(",{0},{0}_sigma,{0}_points,{0}_note", g.name);
  }
  out += "\n";
  for (const FieldFrameRef& f : frames.frames()) {
    const FrameField field = frames.Load(f);
    out += fmt::format("{},{:.6f}", f.frame, f.timestamp_s);
    if (history) out += LoadCells(loads, f.frame);
    for (const GaugeSpec& g : gauges) {
      const GaugeReading r = ReadGauge(g, field);
      if (r.strain) {
        out += fmt::format(",{:.9g},{:.3g},{},", *r.strain, r.sigma, r.points);
      } else {
        out += fmt::format(",,,{},{}", r.points, r.reason);
      }
    }
    out += "\n";
  }
  WriteTextAtomically(file, out);
  return static_cast<int>(frames.frames().size());
}

}  // namespace tubescope
