#include "reports/frames_export.h"

#include <fmt/core.h>

#include <map>
#include <set>

#include "analysis/result_store.h"
#include "core/atomic_file.h"
#include "core/load_history_store.h"

namespace tubescope {
namespace {

std::string Cell(const std::optional<double>& v) { return v ? fmt::format("{:.4f}", *v) : ""; }

}  // namespace

std::string FramesCsv(const TestRecord& record, Database& db) {
  std::vector<FrameTime> times;
  for (const FrameEntry& e : record.Frames()) times.push_back({e.frame, e.timestamp_s});
  const auto stored = LoadHistoryStore(db).Load();
  const double height = record.rig().specimen.height_mm.value_or(0.);
  const std::vector<FrameLoad> loads =
      stored ? JoinFrames(stored->history.samples, stored->offset_s, times, height)
             : std::vector<FrameLoad>{};
  const ResultStore results(db);
  std::map<int, std::vector<Stagger>> staggers;
  std::set<std::string> pairs;
  for (const FrameTime& f : times) {
    staggers[f.frame] = results.FrameStagger(f.frame);
    for (const Stagger& s : staggers[f.frame]) pairs.insert(s.pair);
  }
  std::string out = "frame,timestamp_s,load_kN,displacement_mm,drift_ratio,cycle,half_cycle,peak";
  for (const std::string& p : pairs) out += fmt::format(",stagger_{0}_px_mm,stagger_{0}_pz_mm", p);
  out += '\n';
  for (std::size_t i = 0; i < times.size(); ++i) {
    out += fmt::format("{},{:.3f}", times[i].frame, times[i].timestamp_s);
    const FrameLoad* l = i < loads.size() && loads[i].in_log ? &loads[i] : nullptr;
    if (l) {
      out += fmt::format(",{},{:.4f},{},{},{},{}", Cell(l->load_kN), l->displacement_mm,
                         height > 0. ? fmt::format("{:.6f}", l->drift_ratio) : "", l->cycle,
                         l->half, l->peak ? 1 : 0);
    } else {
      out += ",,,,,,";
    }
    for (const std::string& p : pairs) {
      const Stagger* s = nullptr;
      for (const Stagger& x : staggers[times[i].frame]) s = x.pair == p ? &x : s;
      out += s ? fmt::format(",{:.4f},{:.4f}", s->px_mm, s->pz_mm) : ",,";
    }
    out += '\n';
  }
  return out;
}

int WriteFramesCsv(const TestRecord& record, Database& db, const std::filesystem::path& file) {
  const std::string csv = FramesCsv(record, db);
  WriteTextAtomically(file, csv);
  int rows = -1;
  for (char c : csv) rows += c == '\n';
  return rows;
}

}  // namespace tubescope
