#include "app/progress_bar.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>

namespace tubescope::app {

ProgressCallback MakeProgressBar() {
  struct State {
    std::mutex mutex;
    bool tty = isatty(2);
    int last_decile = -1;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  };
  auto state = std::make_shared<State>();
  return [state](const Progress& p) {
    std::lock_guard lock(state->mutex);
    const double frac = p.total ? static_cast<double>(p.done) / p.total : 0.;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - state->start).count();
    const double eta = frac > 0. ? elapsed * (1. - frac) / frac : 0.;
    if (state->tty) {
      const int width = 30, filled = static_cast<int>(frac * width);
      std::fprintf(stderr, "\r%-9s [%.*s%*s] %zu/%zu  %4.0f s left  %-40.40s", p.stage.c_str(),
                   filled, "==============================", width - filled, "", p.done, p.total,
                   eta, p.message.c_str());
      if (p.done == p.total) std::fputc('\n', stderr);
      std::fflush(stderr);
      return;
    }
    const int decile = static_cast<int>(frac * 10.);
    if (decile != state->last_decile || p.done == p.total) {
      state->last_decile = decile;
      std::fprintf(stderr, "%s: %zu/%zu (%.0f %%), %.0f s elapsed, %s\n", p.stage.c_str(), p.done,
                   p.total, 100. * frac, elapsed, p.message.c_str());
    }
  };
}

}  // namespace tubescope::app
