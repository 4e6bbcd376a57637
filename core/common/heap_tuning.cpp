#include "common/heap_tuning.h"

#include <algorithm>
#include <climits>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace unfold {

bool keep_freed_memory_for_reuse(std::size_t keep_bytes) {
#if defined(__GLIBC__)
  // mallopt takes an int and returns 1 on success; M_MMAP_THRESHOLD is capped at 32 MiB on 64-bit glibc.
  const int keep = static_cast<int>(std::min<std::size_t>(keep_bytes, INT_MAX));
  return mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 && mallopt(M_TOP_PAD, 256 << 20) == 1 &&
         mallopt(M_TRIM_THRESHOLD, keep) == 1;
#else
  (void)keep_bytes;
  return false;
#endif
}

}  // namespace unfold
