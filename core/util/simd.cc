#include "core/util/simd.h"

namespace tubescope {

const char* SimdLevel() {
#if defined(__x86_64__) && defined(__ELF__) && !defined(TUBESCOPE_NO_SIMD_CLONES)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    return "x86-64-v3 (AVX2, FMA)";
  }
#endif
  return "baseline (SSE2)";
}

}  // namespace tubescope
