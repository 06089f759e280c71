#pragma once

#include <string>

#include "core/database/record_summary.h"

namespace tubescope::app {
// Human-readable text of `tubescope info`.
std::string FormatSummary(const Rig& rig, const RecordSummary& summary);
}  // namespace tubescope::app
