// The imported loading history in the record's database (schema v9, docs/database.md): one
// import at a time; a new import replaces the old one in one transaction.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/database/database.h"
#include "core/record/load_history.h"

namespace tubescope {

struct StoredLoadHistory {
  LoadHistory history;
  double offset_s = 0.;         // controller clock + offset_s = the cameras' clock
  std::string sync = "offset";  // offset (given) or auto (estimated)
  std::string sync_note;        // how well an estimated offset is determined
  std::string imported_utc;
};

class LoadHistoryStore {
 public:
  explicit LoadHistoryStore(Database& db) : db_(db) {}
  void Replace(const StoredLoadHistory& h, std::optional<std::int64_t> run_id);
  std::optional<StoredLoadHistory> Load() const;

 private:
  Database& db_;
};

}  // namespace tubescope
