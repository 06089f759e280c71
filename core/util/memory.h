// Process-wide memory policy for the frame loop.
#pragma once

namespace tubescope {

// Every frame allocates and frees tens of megabytes of images, disparity maps and B-spline
// coefficients. glibc serves blocks above 128 KiB-32 MiB by mmap and returns freed memory to the
// kernel, so the next frame pays a page fault per 4 KiB page on first touch: measured on this
// project's build machine (a VM), ~2.5 ms per MiB, 0.1 s of the DIC matcher's 0.15 s set-up per
// pair. This keeps freed blocks (below 32 MiB) in the process for reuse: the resident size stays
// near its peak instead of falling between frames. The threads share two arenas, so the
// blocks freed by one serve the others. Call once at the start of main.
void KeepFreedMemoryForReuse();

}  // namespace tubescope
