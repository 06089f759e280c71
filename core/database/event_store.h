// The record's event log (schema v7, docs/database.md): drift alarms, failed frames, camera
// events and the operator's notes and marks, each with its UTC time, the frame it concerns
// and the run that wrote it. The live path writes it; `info`, reports and the console read it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/database/database.h"

namespace tubescope {

enum class EventKind { kAlarm, kFrameFailed, kCamera, kNote, kMark };
std::string ToString(EventKind k);

struct Event {
  EventKind kind = EventKind::kNote;
  std::optional<int> frame;
  std::string pair;  // the stereo pair it concerns, if any
  std::string message;
  std::optional<std::int64_t> run_id;
  std::string utc;  // set by Add
};

class EventStore {
 public:
  explicit EventStore(Database& db) : db_(db) {}
  // Stores the event stamped now; returns its id.
  std::int64_t Add(Event event);
  std::vector<Event> Events() const;  // in the order added

 private:
  Database& db_;
};

}  // namespace tubescope
