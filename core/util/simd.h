// The instruction sets the hot numeric loops (the IC-GN matcher's, the B-spline sampling) are
// built for. The build targets baseline x86-64 (SSE2), so a binary runs on any x86-64 machine;
// a function marked TUBESCOPE_SIMD_CLONES is compiled twice, once more for x86-64-v3 (AVX2 and
// FMA), and the loader picks the clone the processor runs (GNU ifunc). Elsewhere the mark is
// empty.
#pragma once

#if defined(__x86_64__) && defined(__ELF__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(TUBESCOPE_NO_SIMD_CLONES)
#define TUBESCOPE_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define TUBESCOPE_SIMD_CLONES
#endif

namespace tubescope {

// The clone this processor runs: "x86-64-v3 (AVX2, FMA)" or "baseline (SSE2)".
const char* SimdLevel();

}  // namespace tubescope
