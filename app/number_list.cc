#include "app/number_list.h"

#include <sstream>

#include <fmt/core.h>

#include "core/util/error.h"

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

}  // namespace tubescope::app
