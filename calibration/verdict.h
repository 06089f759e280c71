// The verdict on a calibration (and on each camera and pair of it): good, marginal or bad,
// against the thresholds of docs/calibration.md.
#pragma once

#include <string>

namespace tubescope {

enum class Verdict { kGood, kMarginal, kBad };

std::string ToString(Verdict v);  // "good", "marginal", "bad"
// The inverse of ToString; anything else is kBad (a verdict nobody wrote is not good).
Verdict ParseVerdict(const std::string& s);

}  // namespace tubescope
