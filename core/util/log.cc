#include "core/util/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <memory>
#include <mutex>

namespace tubescope::log {
namespace {

std::atomic<Level> g_level{Level::kInfo};

spdlog::level::level_enum ToSpd(Level level) {
  switch (level) {
    case Level::kDebug:
      return spdlog::level::debug;
    case Level::kInfo:
      return spdlog::level::info;
    case Level::kWarn:
      return spdlog::level::warn;
    case Level::kError:
      return spdlog::level::err;
    case Level::kOff:
      return spdlog::level::off;
  }
  return spdlog::level::info;
}

struct Loggers {
  std::mutex mutex;
  std::shared_ptr<spdlog::logger> console;
};

Loggers& Get() {
  static Loggers* loggers = [] {
    auto* l = new Loggers;
    // Messages go to stderr so that command output on stdout stays parseable.
    auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    l->console = std::make_shared<spdlog::logger>("tubescope", sink);
    l->console->set_pattern("%^[%l]%$ %v");
    l->console->set_level(spdlog::level::trace);
    return l;
  }();
  return *loggers;
}

}  // namespace

void SetLevel(Level level) { g_level = level; }
Level GetLevel() { return g_level; }

void Write(Level level, const std::string& message) {
  if (level < g_level.load() || level == Level::kOff) return;
  Loggers& l = Get();
  std::lock_guard lock(l.mutex);
  l.console->log(ToSpd(level), message);
}

}  // namespace tubescope::log
