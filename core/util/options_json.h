// Options structs (core/util/options.h) as JSON and back: the complete options stored with a run
// (runs.options_json) and read again to reproduce a stored result. Include only in .cc files
// (nlohmann/json is heavy); every field listed in T::Fields is written, a mode by its name.
// Reading: missing keys keep their defaults, unknown keys, values of the wrong type and names a
// mode does not have are an OptionError naming the key.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/util/options.h"

namespace tubescope::options {
namespace detail {

struct NameCollector {
  std::vector<std::string> names;
  template <typename F>
  void operator()(const char* name, F&) {
    names.emplace_back(name);
  }
};

template <typename T>
concept OptionsStruct = requires(T& t, NameCollector& v) {
  T::Fields(t, v);
};
template <typename T>
concept EigenVector = requires(const T& t) {
  T::RowsAtCompileTime;
  t.size();
  t(0);
};

template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};
// A list of options structs (e.g. one per camera): a JSON array of objects.
template <typename T>
concept StructList = IsVector<T>::value && OptionsStruct<typename T::value_type>;

template <typename F>
nlohmann::json ToValue(const F& f);

struct JsonWriter {
  nlohmann::json* out;
  template <typename F>
  void operator()(const char* name, const F& f) {
    (*out)[name] = ToValue(f);
  }
};

template <typename F>
nlohmann::json ToValue(const F& f) {
  if constexpr (OptionsStruct<F>) {
    nlohmann::json o = nlohmann::json::object();
    JsonWriter w{&o};
    F::Fields(f, w);
    return o;
  } else if constexpr (StructList<F>) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& item : f) a.push_back(ToValue(item));
    return a;
  } else if constexpr (IsOptional<F>::value) {
    return f ? ToValue(*f) : nlohmann::json();
  } else if constexpr (Mode<F>) {
    return tubescope::ToString(f);
  } else if constexpr (EigenVector<F>) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < static_cast<int>(f.size()); ++i) a.push_back(f(i));
    return a;
  } else {
    return nlohmann::json(f);
  }
}

template <typename F>
void FromValue(const nlohmann::json& j, F& f, const std::string& name);

struct JsonReader {
  const nlohmann::json* in;
  std::string prefix;
  template <typename F>
  void operator()(const char* name, F& f) {
    if (in->contains(name)) FromValue((*in)[name], f, prefix + name);
  }
};

template <typename F>
void FromValue(const nlohmann::json& j, F& f, const std::string& name) {
  if constexpr (OptionsStruct<F>) {
    Expect(j.is_object(), name, j.dump(), "an object");
    NameCollector names;
    F::Fields(f, names);
    for (const auto& item : j.items()) {
      bool known = false;
      for (const std::string& n : names.names) known |= n == item.key();
      Expect(known, (name.empty() ? "" : name + ".") + item.key(), item.value().dump(),
             "a known option (not one of this version)");
    }
    JsonReader r{&j, name.empty() ? "" : name + "."};
    F::Fields(f, r);
  } else if constexpr (StructList<F>) {
    Expect(j.is_array(), name, j.dump(), "an array of objects");
    f.assign(j.size(), typename F::value_type{});
    for (std::size_t i = 0; i < j.size(); ++i) FromValue(j[i], f[i], fmt::format("{}[{}]", name, i));
  } else if constexpr (IsOptional<F>::value) {
    if (j.is_null()) {
      f.reset();
    } else {
      typename F::value_type v{};
      FromValue(j, v, name);
      f = v;
    }
  } else if constexpr (Mode<F>) {
    Expect(j.is_string(), name, j.dump(), Choices<F>());
    f = options::Parse<F>(j.get<std::string>(), name);
  } else if constexpr (EigenVector<F>) {
    Expect(j.is_array() && static_cast<int>(j.size()) == static_cast<int>(f.size()), name, j.dump(),
           fmt::format("an array of {} numbers", f.size()));
    for (int i = 0; i < static_cast<int>(f.size()); ++i) FromValue(j[i], f(i), name);
  } else if constexpr (std::is_same_v<F, bool>) {
    Expect(j.is_boolean(), name, j.dump(), "true or false");
    f = j.get<bool>();
  } else if constexpr (std::is_arithmetic_v<F>) {
    Expect(j.is_number(), name, j.dump(), "a number");
    f = j.get<F>();
  } else if constexpr (std::is_same_v<F, std::string>) {
    Expect(j.is_string(), name, j.dump(), "a string");
    f = j.get<std::string>();
  } else {
    try {
      f = j.get<F>();
    } catch (const nlohmann::json::exception&) {
      Expect(false, name, j.dump(), "a value of the option's type");
    }
  }
}

}  // namespace detail

template <typename T>
nlohmann::json ToJsonValue(const T& options) {
  return detail::ToValue(options);
}

template <typename T>
std::string ToJson(const T& options) {
  return detail::ToValue(options).dump();
}

// Throws Error (not JSON).
inline nlohmann::json ParseJson(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("stored options are not JSON: ") + e.what());
  }
}

// Throws OptionError naming the key (unknown key, wrong type, a name not of the mode).
template <typename T>
T FromJsonValue(const nlohmann::json& j) {
  T options{};
  detail::FromValue(j, options, "");
  return options;
}

// Throws OptionError naming the key (unknown key, wrong type) or Error (not JSON).
template <typename T>
T FromJson(const std::string& text) {
  return FromJsonValue<T>(ParseJson(text));
}

}  // namespace tubescope::options
