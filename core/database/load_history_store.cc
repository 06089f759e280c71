#include "core/database/load_history_store.h"

#include "core/database/run_store.h"

namespace tubescope {
namespace {

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += (s.empty() ? "" : "\n") + l;
  return s;
}

std::vector<std::string> SplitLines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a < s.size()) {
    const std::size_t b = s.find('\n', a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

}  // namespace

void LoadHistoryStore::Replace(const StoredLoadHistory& s, std::optional<std::int64_t> run_id) {
  const LoadHistory& h = s.history;
  db_.Transaction([&] {
    db_.Execute("DELETE FROM load_samples");
    db_.Execute("DELETE FROM load_history");
    db_.Execute(
        "INSERT INTO load_history (id, source, layout, title, time_column, displacement_column, "
        "load_column, cycle_column, time_unit, displacement_unit, load_unit, offset_s, sync, "
        "sync_note, imported_utc, run_id) VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        h.source, h.layout, JoinLines(h.title), h.time_column, h.displacement_column, h.load_column,
        h.cycle_column, h.time_unit, h.displacement_unit, h.load_unit, s.offset_s, s.sync,
        s.sync_note, NowUtc(), run_id);
    Statement insert = db_.Prepare(
        "INSERT INTO load_samples (i, time_s, displacement_mm, load_kn, cycle) VALUES (?, ?, ?, "
        "?, ?)");
    for (std::size_t i = 0; i < h.samples.size(); ++i) {
      const LoadSample& p = h.samples[i];
      insert.Bind(static_cast<std::int64_t>(i), p.time_s, p.displacement_mm, p.load_kN, p.cycle)
          .Run();
    }
  });
}

std::optional<StoredLoadHistory> LoadHistoryStore::Load() const {
  Statement st = db_.Prepare(
      "SELECT source, layout, title, time_column, displacement_column, load_column, "
      "cycle_column, time_unit, displacement_unit, load_unit, offset_s, sync, sync_note, "
      "imported_utc FROM load_history WHERE id = 1");
  if (!st.Step()) return std::nullopt;
  StoredLoadHistory s;
  LoadHistory& h = s.history;
  std::string title;
  st.Read(h.source, h.layout, title, h.time_column, h.displacement_column, h.load_column,
          h.cycle_column, h.time_unit, h.displacement_unit, h.load_unit, s.offset_s, s.sync,
          s.sync_note, s.imported_utc);
  h.title = SplitLines(title);
  Statement rows =
      db_.Prepare("SELECT time_s, displacement_mm, load_kn, cycle FROM load_samples ORDER BY i");
  while (rows.Step()) {
    LoadSample p;
    rows.Read(p.time_s, p.displacement_mm, p.load_kN, p.cycle);
    h.samples.push_back(p);
  }
  return s;
}

}  // namespace tubescope
