// Error types. Bugs abort through TS_CHECK; bad input, files, SQLite and camera faults
// throw one of these, with a one-line message naming the thing at fault.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace tubescope {

// A runtime failure (exit code 1). The message is one line and names what failed.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Bad input: a file, a key in it, or a line of it is not what was expected.
class InputError : public Error {
 public:
  // "<file>: <key>: expected <what>" (key may be empty).
  InputError(const std::filesystem::path& file, std::string_view key, std::string_view what);
  // "<file>:<line>: <what>".
  InputError(const std::filesystem::path& file, int line, std::string_view what);

  const std::filesystem::path& file() const { return file_; }
  const std::string& key() const { return key_; }
  // What was wrong, without the file and key (for messages that name the file otherwise).
  const std::string& what_was_wrong() const { return what_; }

 private:
  std::filesystem::path file_;
  std::string key_, what_;
};

// A database failure; the message names the database file and the SQL step.
class StoreError : public Error {
 public:
  using Error::Error;
};

namespace internal {
[[noreturn]] void CheckFailed(const char* condition, const char* file, int line,
                              const std::string& message);
}  // namespace internal

}  // namespace tubescope

// Aborts on a broken invariant (a bug, never bad input).
#define TS_CHECK(cond, ...)                                                       \
  do {                                                                            \
    if (!(cond)) {                                                                \
      ::tubescope::internal::CheckFailed(#cond, __FILE__, __LINE__,               \
                                         ::std::string(__VA_OPT__(__VA_ARGS__))); \
    }                                                                             \
  } while (false)
