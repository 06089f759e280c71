#include "core/util/error.h"

#include <cstdio>
#include <cstdlib>

namespace tubescope {
namespace {
std::string Join(const std::filesystem::path& file, std::string_view key, std::string_view what) {
  std::string message = file.string();
  if (!key.empty()) {
    message += ": key '";
    message += key;
    message += "'";
  }
  message += ": ";
  message += what;
  return message;
}
}  // namespace

InputError::InputError(const std::filesystem::path& file, std::string_view key,
                       std::string_view what)
    : Error(Join(file, key, what)), file_(file), key_(key), what_(what) {}

InputError::InputError(const std::filesystem::path& file, int line, std::string_view what)
    : Error(file.string() + ":" + std::to_string(line) + ": " + std::string(what)),
      file_(file),
      what_(what) {}

namespace internal {
void CheckFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "tubescope: internal error: check '%s' failed at %s:%d%s%s\n", condition,
               file, line, message.empty() ? "" : ": ", message.c_str());
  std::abort();
}
}  // namespace internal
}  // namespace tubescope
