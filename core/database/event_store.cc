#include "core/database/event_store.h"

#include <array>

#include "core/database/run_store.h"
#include "core/util/error.h"

namespace tubescope {
namespace {

constexpr std::array<const char*, 5> kKinds = {"alarm", "frame_failed", "camera", "note", "mark"};

EventKind ParseKind(const std::string& s) {
  for (std::size_t i = 0; i < kKinds.size(); ++i) {
    if (s == kKinds[i]) return static_cast<EventKind>(i);
  }
  throw StoreError("events: unknown kind '" + s + "'");
}

}  // namespace

std::string ToString(EventKind k) { return kKinds.at(static_cast<std::size_t>(k)); }

std::int64_t EventStore::Add(Event e) {
  e.utc = NowUtc();
  db_.Execute(
      "INSERT INTO events (utc, kind, frame, pair, message, run_id) VALUES (?, ?, ?, ?, ?, ?)",
      e.utc, ToString(e.kind), e.frame, e.pair, e.message, e.run_id);
  return db_.LastInsertRowId();
}

std::vector<Event> EventStore::Events() const {
  Statement st =
      db_.Prepare("SELECT kind, frame, pair, message, run_id, utc FROM events ORDER BY id");
  std::vector<Event> out;
  while (st.Step()) {
    Event e;
    std::string kind;
    st.Read(kind, e.frame, e.pair, e.message, e.run_id, e.utc);
    e.kind = ParseKind(kind);
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace tubescope
