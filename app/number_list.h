// Comma-separated numbers on the command line (--init, --roi, --box, --board, ...).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace tubescope::app {

// "1,2.5,-3" -> {1, 2.5, -3}. `count` > 0: exactly that many. Throws Error naming `option`
// and what was expected.
std::vector<double> ParseNumberList(const std::string& s, std::size_t count,
                                    const std::string& option);

}  // namespace tubescope::app
