// Numbers on the command line: comma-separated lists (--init, --roi, --box, --board, ...) and
// frame ranges (--frames).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tubescope::app {

// "1,2.5,-3" -> {1, 2.5, -3}. `count` > 0: exactly that many. Throws Error naming `option`
// and what was expected.
std::vector<double> ParseNumberList(const std::string& s, std::size_t count,
                                    const std::string& option);

// An inclusive frame range: "A:B", "A:", ":B" or "A" (frames >= 0); "" has no bounds. Throws
// Error naming --frames and what was expected (a malformed number, A after B).
struct FrameBounds {
  std::optional<int> first, last;
};
FrameBounds ParseFrameRange(const std::string& s);

// "A:B" with both bounds, as (A, B); throws OptionError naming `option` and what was expected.
std::pair<int, int> ParseClosedFrameRange(const std::string& s, const std::string& option,
                                          const std::string& what);

}  // namespace tubescope::app
