// Logging facade. Library code never prints: it logs here (spdlog behind it) and
// reports progress through a ProgressCallback.
#pragma once

#include <fmt/core.h>

#include <string>

namespace tubescope::log {

enum class Level { kDebug, kInfo, kWarn, kError, kOff };

// Global level; messages below it are dropped. Default kInfo.
void SetLevel(Level level);
Level GetLevel();

void Write(Level level, const std::string& message);

template <typename... Args>
void Debug(fmt::format_string<Args...> f, Args&&... args) {
  if (GetLevel() <= Level::kDebug)
    Write(Level::kDebug, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Info(fmt::format_string<Args...> f, Args&&... args) {
  if (GetLevel() <= Level::kInfo) Write(Level::kInfo, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Warn(fmt::format_string<Args...> f, Args&&... args) {
  if (GetLevel() <= Level::kWarn) Write(Level::kWarn, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void Error(fmt::format_string<Args...> f, Args&&... args) {
  if (GetLevel() <= Level::kError)
    Write(Level::kError, fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace tubescope::log
