#include "app/number_list.h"

#include <sstream>

#include <fmt/core.h>

#include "core/util/error.h"
#include "core/util/options.h"

namespace tubescope::app {

std::vector<double> ParseNumberList(const std::string& s, std::size_t count,
                                    const std::string& option) {
  const std::string expected =
      count > 0 ? fmt::format("{} comma-separated numbers", count) : "comma-separated numbers";
  std::vector<double> v;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw Error(fmt::format("{}: expected {}, got '{}' ('{}' is not a number)", option, expected,
                              s, part));
    }
  }
  if (count > 0 && v.size() != count) {
    throw Error(fmt::format("{}: expected {}, got '{}'", option, expected, s));
  }
  return v;
}

FrameBounds ParseFrameRange(const std::string& s) {
  FrameBounds o;
  if (s.empty()) return o;
  auto number = [&](const std::string& part) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != part.size() || v < 0) {
      throw Error("--frames '" + s + "': expected A:B with frame numbers >= 0 (A:, :B or A too)");
    }
    return v;
  };
  const auto colon = s.find(':');
  if (colon == std::string::npos) {
    o.first = o.last = number(s);
    return o;
  }
  if (colon > 0) o.first = number(s.substr(0, colon));
  if (colon + 1 < s.size()) o.last = number(s.substr(colon + 1));
  if (o.first && o.last && *o.first > *o.last) {
    throw Error("--frames '" + s + "': the first frame is after the last");
  }
  return o;
}

std::pair<int, int> ParseClosedFrameRange(const std::string& s, const std::string& option,
                                          const std::string& what) {
  const auto expected = [&] { return OptionError(option, s, "A:B, " + what + " (0 <= A <= B)"); };
  FrameBounds b;
  try {
    b = ParseFrameRange(s);
  } catch (const Error&) {
    throw expected();
  }
  if (s.find(':') == std::string::npos || !b.first || !b.last) throw expected();
  return {*b.first, *b.last};
}

}  // namespace tubescope::app
