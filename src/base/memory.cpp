#include "gadfly/base/memory.hpp"

#include <cstdlib>  // defines __GLIBC__ on glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace gadfly::memory {

void keep_freed_memory() {
#if defined(__GLIBC__)  // a platform test: mallopt exists in glibc only
  // Every block from the heap (no mmap), and never trim its top: freed pages stay mapped, so a
  // buffer of the next step reuses them without page faults.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, -1);  // -1 as size_t: never
#endif
}

}  // namespace gadfly::memory
