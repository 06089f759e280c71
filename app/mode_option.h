// A processing mode (core/util/options.h: an enum class with a table of names) as a
// command-line option: its names are the accepted values (anything else is CLI11's usage
// error, exit 2), the current value is the default shown in --help.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "core/util/options.h"

namespace tubescope::app {

// `value` must outlive the parse (a member of the command's argument struct).
template <Mode E>
CLI::Option* AddModeOption(CLI::App& cmd, const std::string& name, E& value,
                           const std::string& help) {
  return cmd
      .add_option_function<std::string>(
          name, [&value, name](const std::string& s) { value = options::Parse<E>(s, name); }, help)
      ->check(CLI::IsMember(options::NameList<E>()))
      ->default_str(ToString(value));
}

}  // namespace tubescope::app
