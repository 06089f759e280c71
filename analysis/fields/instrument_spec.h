// The command-line and rig.yaml text of a virtual instrument (a gauge, an extensometer):
// colon-separated parts, the first a name a CSV column can carry.
#pragma once

#include <string>
#include <vector>

namespace tubescope {

// `text` split at ':' into exactly `parts` parts, the first a non-empty name without commas,
// spaces or quotes. Throws Error "<kind> '<text>': expected <usage>" or naming what is wrong.
std::vector<std::string> SplitInstrument(const char* kind, const std::string& text,
                                         std::size_t parts, const char* usage);

// `part` as a finite number; Error "<kind> '<text>': <what> '<part>' is not a number".
double InstrumentNumber(const char* kind, const std::string& text, const std::string& part,
                        const char* what);

}  // namespace tubescope
