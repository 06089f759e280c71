// Forward migrations of results/tubescope.db; migration i brings user_version i-1 to i.
// Internal to core (database.cc); documented in docs/database.md.
#pragma once

#include <vector>

namespace tubescope::internal {
struct Migration {
  int version;
  const char* description;
  const char* sql;
};
const std::vector<Migration>& Migrations();
}  // namespace tubescope::internal
