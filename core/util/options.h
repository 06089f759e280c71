// Options structs (one per algorithm, with commented defaults; docs/conventions.md) list each
// of their fields once, in a static member template:
//
//   struct StereoOptions {
//     int block_size = 3;  // ...
//     template <class Self, class Visit>
//     static void Fields(Self& s, Visit& v) {
//       v("block_size", s.block_size);
//     }
//     void Check() const;  // throws OptionError naming the field and what was expected
//   };
//
// From that one list come the JSON stored with a run (core/util/options_json.h), reading it back
// to reproduce a stored result, and ListsEveryField<T>(): whether the list names every
// member (tests/core/util/options_test.cc and each layer's options test hold every struct to it).
#pragma once

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/util/error.h"

namespace tubescope {

// A bad option value: "option stereo.block_size = 4: expected an odd number from 1 to 11".
class OptionError : public Error {
 public:
  OptionError(std::string option, std::string value, std::string expected);
  const std::string& option() const { return option_; }
  // The same error with the option's name prefixed by the struct that holds it.
  OptionError Within(std::string_view parent) const;

 private:
  std::string option_, value_, expected_;
};

// One value of a mode and its name (the name stored with a run and given on the command line).
template <typename E>
struct NamedValue {
  E value;
  std::string_view name;
};

// An enum class with a table of names: `Names(E{})`, found by argument-dependent lookup.
template <typename E>
concept Mode = std::is_enum_v<E> && requires {
  Names(E{});
};

// The name of a mode's value.
template <Mode E>
std::string ToString(E value) {
  for (const auto& [v, name] : Names(E{})) {
    if (v == value) return std::string(name);
  }
  return std::to_string(static_cast<int>(value));  // a value outside the table: a bug
}

namespace options {

// The names of a mode's values, in the table's order ("height_field", "poisson").
template <Mode E>
std::vector<std::string> NameList() {
  std::vector<std::string> names;
  for (const auto& named : Names(E{})) names.emplace_back(named.name);
  return names;
}

// The names as a sentence: "a, b or c".
template <Mode E>
std::string Choices() {
  const std::vector<std::string> names = NameList<E>();
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  }
  return out;
}

// The value named `text`; throws OptionError(option, 'text', Choices) for any other text.
template <Mode E>
E Parse(std::string_view text, std::string_view option) {
  for (const auto& [v, name] : Names(E{})) {
    if (name == text) return v;
  }
  throw OptionError(std::string(option), "'" + std::string(text) + "'", Choices<E>());
}

// Throws OptionError(name, value, expected) unless `ok`.
template <typename T>
void Expect(bool ok, std::string_view name, const T& value, std::string_view expected) {
  if (ok) return;
  if constexpr (std::is_same_v<T, std::string> || std::is_convertible_v<T, std::string_view>) {
    throw OptionError(std::string(name), fmt::format("'{}'", value), std::string(expected));
  } else if constexpr (std::is_same_v<T, bool>) {
    throw OptionError(std::string(name), value ? "true" : "false", std::string(expected));
  } else {
    throw OptionError(std::string(name), fmt::format("{}", value), std::string(expected));
  }
}

template <typename T>
bool IsFinite(T value) {
  if constexpr (std::is_floating_point_v<T>) {
    return std::isfinite(value);
  } else {
    return true;
  }
}

// The usual checks: a finite number > 0 (>= 0), a number (finite) in [lo, hi].
template <typename T>
void ExpectPositive(std::string_view name, T value) {
  Expect(value > 0 && IsFinite(value), name, value, "a number > 0");
}
template <typename T>
void ExpectNonNegative(std::string_view name, T value) {
  Expect(value >= 0 && IsFinite(value), name, value, "a number >= 0");
}
template <typename T>
void ExpectInRange(std::string_view name, T value, T lo, T hi) {
  Expect(value >= lo && value <= hi, name, value, fmt::format("a number from {} to {}", lo, hi));
}

// Runs nested.Check(args...), naming its errors "parent.field".
template <typename T, typename... Args>
void CheckWithin(std::string_view parent, const T& nested, const Args&... args) {
  try {
    nested.Check(args...);
  } catch (const OptionError& e) {
    throw e.Within(parent);
  }
}

namespace detail {

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

// Converts to any member type in an unevaluated aggregate initialization (optionals are
// reached through their converting constructor), to count an aggregate's members.
struct AnyMember {
  template <typename T>
  requires(!IsOptional<T>::value) operator T() const;
};

template <typename T, std::size_t... I>
constexpr bool InitializableWith(std::index_sequence<I...>) {
  return requires { T{(void(I), AnyMember{})...}; };
}

struct Counter {
  std::size_t n = 0;
  template <typename F>
  void operator()(const char*, F&) {
    ++n;
  }
};

}  // namespace detail

// Number of members of an aggregate (its brace-initializable arity).
template <typename T, std::size_t N = 0>
constexpr std::size_t MemberCount() {
  static_assert(std::is_aggregate_v<T>, "options structs are aggregates");
  if constexpr (N > 96) {
    return N;
  } else if constexpr (detail::InitializableWith<T>(std::make_index_sequence<N + 1>{})) {
    return MemberCount<T, N + 1>();
  } else {
    return N;
  }
}

template <typename T>
std::size_t FieldCount() {
  T t{};
  detail::Counter c;
  T::Fields(t, c);
  return c.n;
}

// Whether T::Fields names as many fields as T has members.
template <typename T>
bool ListsEveryField() {
  return FieldCount<T>() == MemberCount<T>();
}

}  // namespace options
}  // namespace tubescope
