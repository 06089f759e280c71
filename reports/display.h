// VTK in Debian renders through an X display (also offscreen). Without one VTK aborts the
// process, so every rendering entry point checks first and throws a clear Error instead.
#pragma once

#include <cstdlib>

#include "core/util/error.h"

namespace tubescope {

inline bool HaveDisplay() {
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

inline void RequireDisplay() {
  if (!HaveDisplay()) {
    throw Error(
        "rendering needs an X display (VTK): set DISPLAY or run the command under xvfb-run, "
        "e.g. `xvfb-run -a tubescope report <record>`");
  }
}

}  // namespace tubescope
