#include "analysis/fields/instrument_spec.h"

#include <fmt/core.h>

#include <cmath>
#include <sstream>

#include "core/util/error.h"

namespace tubescope {

std::vector<std::string> SplitInstrument(const char* kind, const std::string& text,
                                         std::size_t count, const char* usage) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
  if (parts.size() != count || parts[0].empty()) {
    throw Error(fmt::format("{} '{}': expected {}", kind, text, usage));
  }
  if (parts[0].find_first_of(", \t\"") != std::string::npos) {
    throw Error(fmt::format("{} '{}': its name may not hold commas, spaces or quotes", kind, text));
  }
  return parts;
}

double InstrumentNumber(const char* kind, const std::string& text, const std::string& part,
                        const char* what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(part, &used);
    if (used == part.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw Error(fmt::format("{} '{}': {} '{}' is not a number", kind, text, what, part));
}

}  // namespace tubescope
