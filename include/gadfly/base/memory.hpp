/// @file memory.hpp  How the process's heap treats freed memory.
#pragma once

namespace gadfly::memory {

/// Keep freed memory in the heap for reuse instead of returning it to the system. Call first in
/// main(). A step allocates and frees the same large buffers (queries, results, neighbour lists,
/// tree nodes) every time; returned to the system (glibc's default for blocks above its mmap
/// threshold, up to 32 MiB) each one is faulted in page by page again at the next step, which
/// cost 13 % of a 147k-particle MFM run on one thread (docs/benchmarks.md). The peak resident
/// size is what the run uses anyway (GADGET-4 holds MaxMemSize from the start). No effect
/// outside glibc.
void keep_freed_memory();

}  // namespace gadfly::memory
