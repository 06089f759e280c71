#include "app/live_summary.h"

#include <algorithm>
#include <cstdio>

namespace tubescope::app {

void PrintRecorderSummary(const RecorderSummary& s) {
  std::printf(
      "%d shots (%d complete, %d incomplete, %d late, %d over the skew tolerance) in %.1f s; "
      "CPU %.1f s (%.0f %% of one core)\n",
      s.shots, s.complete, s.incomplete, s.late, s.skew_exceeded, s.seconds, s.cpu_seconds,
      s.seconds > 0 ? 100. * s.cpu_seconds / s.seconds : 0.);
  std::printf("shot start after its tick: median %.1f ms, p99 %.1f ms, max %.1f ms\n",
              s.start_delay_median_ms, s.start_delay_p99_ms, s.start_delay_max_ms);
  std::printf("%-6s %-12s %6s %6s %6s %6s %8s %8s %9s %8s\n", "camera", "serial", "shots", "failed",
              "incomp", "reconn", "resent", "missing", "MB/s", "skew ms");
  for (const CameraStatsRow& c : s.cameras) {
    std::printf("%-6s %-12s %6lld %6lld %6lld %6lld %8lld %8lld %9.2f %8.1f\n", c.camera.c_str(),
                c.serial.c_str(), static_cast<long long>(c.shots_ok),
                static_cast<long long>(c.failures), static_cast<long long>(c.incomplete_buffers),
                static_cast<long long>(c.reconnects), static_cast<long long>(c.resent_packets),
                static_cast<long long>(c.missing_packets), c.bandwidth_mb_s(), c.max_skew_ms);
  }
}

void PrintLatencies(const char* what, std::vector<double> values, const char* unit) {
  if (values.empty()) return;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5)];
  };
  std::printf("%s: median %.2f %s, p95 %.2f %s, max %.2f %s (%zu frames)\n", what, at(0.5), unit,
              at(0.95), unit, values.back(), unit, values.size());
}

}  // namespace tubescope::app
