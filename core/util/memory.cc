#include "core/util/memory.h"

#include <cstdlib>  // defines __GLIBC__ where it is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace tubescope {

void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  // Fixed thresholds (setting them turns glibc's adaptive ones off): blocks up to 32 MiB (the
  // largest mmap threshold glibc accepts) come from the heap, which is trimmed only when more
  // than 1 GiB lies free at its top.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // Two arenas for every thread (glibc's default is up to eight per core): each arena keeps its
  // own freed blocks, so with a frame's many worker threads the blocks one thread freed were
  // not there for the next; docs/analysis.md, "Memory".
  mallopt(M_ARENA_MAX, 2);
#endif
}

}  // namespace tubescope
