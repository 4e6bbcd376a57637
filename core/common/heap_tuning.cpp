#include "common/heap_tuning.h"

#include <algorithm>
#include <climits>
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#endif

namespace unfold {
namespace {

constexpr int kTopPad = 256 << 20;  //!< the heap grows this much beyond a request

}  // namespace

bool keep_freed_memory_for_reuse(std::size_t keep_bytes) {
#if defined(__GLIBC__)
  // mallopt takes an int and returns 1 on success; M_MMAP_THRESHOLD is capped at 32 MiB on 64-bit glibc.
  const int keep = static_cast<int>(std::min<std::size_t>(keep_bytes, INT_MAX));
  return mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 && mallopt(M_TOP_PAD, kTopPad) == 1 &&
         mallopt(M_TRIM_THRESHOLD, keep) == 1;
#else
  (void)keep_bytes;
  return false;
#endif
}

bool reserve_heap_on_huge_pages(std::size_t bytes) {
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  // The heap grows by the top pad beyond a request: a probe with a pad of `bytes` reserves them at once
  // (unless the heap's free top already holds the probe). The free top is where the next blocks come from.
  if (mallopt(M_TOP_PAD, static_cast<int>(std::min<std::size_t>(bytes, INT_MAX))) != 1) return false;
  void* probe = std::malloc(16 << 20);                   // less than the mmap threshold, so from the heap
  if (probe) static_cast<volatile char*>(probe)[0] = 0;  // used, so that the pair is not optimized away
  std::free(probe);
  if (mallopt(M_TOP_PAD, kTopPad) != 1) return false;
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t top = mallinfo2().keepcost;  // the free chunk at the heap's top
  const std::uintptr_t first = (end - std::min(top, end) + kHugePage - 1) & ~(kHugePage - 1);
  if (end <= first) return false;
  return madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE) == 0;
#else
  (void)bytes;
  return false;
#endif
}

void fault_in_thread_heap(std::size_t bytes) {
  constexpr std::size_t kPage = 4096;
  auto* block = static_cast<volatile char*>(std::malloc(bytes));  // volatile: the writes must happen
  if (!block) return;
  for (std::size_t i = 0; i < bytes; i += kPage) block[i] = 0;
  std::free(const_cast<char*>(block));
}

}  // namespace unfold
