#include "core/database/gauge_log_store.h"

#include <cmath>
#include <limits>

#include "core/database/run_store.h"

namespace tubescope {

void GaugeLogStore::Replace(const StoredGaugeLog& g) {
  const GaugeLog& log = g.log;
  std::string title;
  for (const std::string& l : log.title) title += (title.empty() ? "" : "\n") + l;
  db_.Transaction([&] {
    db_.Execute("DELETE FROM gauge_values");
    db_.Execute("DELETE FROM gauge_samples");
    db_.Execute("DELETE FROM gauge_channels");
    db_.Execute("DELETE FROM gauge_log");
    db_.Execute(
        "INSERT INTO gauge_log (id, source, layout, title, time_column, time_unit, offset_s, "
        "sync, sync_note, imported_utc) VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        log.source, log.layout, title, log.time_column, log.time_unit, g.offset_s, g.sync,
        g.sync_note, NowUtc());
    Statement channel =
        db_.Prepare("INSERT INTO gauge_channels (channel, name, unit) VALUES (?, ?, ?)");
    for (std::size_t c = 0; c < log.channels.size(); ++c) {
      channel.Bind(static_cast<std::int64_t>(c), log.channels[c].name, log.channels[c].unit).Run();
    }
    Statement sample = db_.Prepare("INSERT INTO gauge_samples (i, time_s) VALUES (?, ?)");
    Statement value = db_.Prepare("INSERT INTO gauge_values (channel, i, strain) VALUES (?, ?, ?)");
    for (std::size_t i = 0; i < log.time_s.size(); ++i) {
      const auto row = static_cast<std::int64_t>(i);
      sample.Bind(row, log.time_s[i]).Run();
      for (std::size_t c = 0; c < log.channels.size(); ++c) {
        const double v = log.channels[c].strain[i];
        value
            .Bind(static_cast<std::int64_t>(c), row,
                  std::isfinite(v) ? std::optional<double>(v) : std::nullopt)
            .Run();
      }
    }
  });
}

std::optional<StoredGaugeLog> GaugeLogStore::Load() const {
  Statement st = db_.Prepare(
      "SELECT source, layout, title, time_column, time_unit, offset_s, sync, sync_note, "
      "imported_utc FROM gauge_log WHERE id = 1");
  if (!st.Step()) return std::nullopt;
  StoredGaugeLog g;
  GaugeLog& log = g.log;
  std::string title;
  st.Read(log.source, log.layout, title, log.time_column, log.time_unit, g.offset_s, g.sync,
          g.sync_note, g.imported_utc);
  for (std::size_t a = 0; a < title.size();) {
    const std::size_t b = std::min(title.find('\n', a), title.size());
    log.title.push_back(title.substr(a, b - a));
    a = b + 1;
  }
  Statement channels = db_.Prepare("SELECT name, unit FROM gauge_channels ORDER BY channel");
  while (channels.Step()) {
    GaugeChannel c;
    channels.Read(c.name, c.unit);
    log.channels.push_back(std::move(c));
  }
  Statement samples = db_.Prepare("SELECT time_s FROM gauge_samples ORDER BY i");
  while (samples.Step()) {
    double t = 0.;
    samples.Read(t);
    log.time_s.push_back(t);
  }
  for (GaugeChannel& c : log.channels) {
    c.strain.assign(log.time_s.size(), std::numeric_limits<double>::quiet_NaN());
  }
  Statement values = db_.Prepare("SELECT channel, i, strain FROM gauge_values");
  while (values.Step()) {
    std::int64_t c = 0, i = 0;
    std::optional<double> v;
    values.Read(c, i, v);
    if (v && c >= 0 && static_cast<std::size_t>(c) < log.channels.size() && i >= 0 &&
        static_cast<std::size_t>(i) < log.time_s.size()) {
      log.channels[static_cast<std::size_t>(c)].strain[static_cast<std::size_t>(i)] = *v;
    }
  }
  return g;
}

}  // namespace tubescope
