#include "core/util/options.h"

namespace tubescope {

OptionError::OptionError(std::string option, std::string value, std::string expected)
    : Error("option " + option + " = " + value + ": expected " + expected),
      option_(std::move(option)),
      value_(std::move(value)),
      expected_(std::move(expected)) {}

OptionError OptionError::Within(std::string_view parent) const {
  return OptionError(std::string(parent) + "." + option_, value_, expected_);
}

}  // namespace tubescope
