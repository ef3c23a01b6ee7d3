#include "matching/allocator.h"

#include <cstdlib>  // defines __GLIBC__ with glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace matchloc {

bool keep_freed_memory_for_reuse() {
#if defined(__GLIBC__)
  // Blocks up to 32 MB (glibc's largest allowed threshold) come from the heap instead of their
  // own mappings, and the heap is not trimmed below 1 GB.
  const bool heap = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  const bool trim = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  return heap && trim;
#else
  return false;
#endif
}

}  // namespace matchloc
