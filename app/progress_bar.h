// Terminal progress for long commands: a bar on stderr when it is a terminal, otherwise
// one line every 10 %.
#pragma once

#include "core/util/progress.h"

namespace tubescope::app {
ProgressCallback MakeProgressBar();
}  // namespace tubescope::app
