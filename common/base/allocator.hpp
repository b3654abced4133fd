#pragma once
// Keeping freed memory in the process: the trainer, the planner and the benchmarks allocate batches
// of points (megabytes) and free them again many times a second.

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace lsp {

/// Makes glibc's malloc keep freed blocks for reuse instead of returning them to the kernel. By
/// default a block above the mmap threshold (128 KiB, raised only up to 32 MiB) is unmapped when
/// freed, and the heap's top trimmed, so every new batch page-faults its memory in again: a fifth of
/// push training's CPU time went to those faults (docs/decisions/first-run.md). A no-op elsewhere.
inline void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace lsp
