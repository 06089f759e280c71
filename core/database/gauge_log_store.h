// The imported strain gauge log in the record's database (schema v15, docs/database.md): one
// import at a time; a new import replaces the old one in one transaction.
#pragma once

#include <optional>
#include <string>

#include "core/database/database.h"
#include "core/record/gauge_log.h"

namespace tubescope {

struct StoredGaugeLog {
  GaugeLog log;
  double offset_s = 0.;         // logger clock + offset_s = the cameras' clock
  std::string sync = "offset";  // offset (given) or auto (estimated)
  std::string sync_note;        // how well an estimated offset is determined
  std::string imported_utc;
};

class GaugeLogStore {
 public:
  explicit GaugeLogStore(Database& db) : db_(db) {}
  void Replace(const StoredGaugeLog& g);
  std::optional<StoredGaugeLog> Load() const;

 private:
  Database& db_;
};

}  // namespace tubescope
