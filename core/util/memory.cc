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
#endif
}

}  // namespace tubescope
