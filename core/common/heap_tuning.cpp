#include "common/heap_tuning.h"

#include <algorithm>
#include <climits>
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <utility>
#endif

namespace unfold {
namespace {

constexpr int kTopPad = 256 << 20;  //!< the heap grows this much beyond a request
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE)
constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;

//! The first 2 MiB boundary at or above `at`.
constexpr std::uintptr_t huge_page_above(std::uintptr_t at) {
  return (at + kHugePage - 1) & ~(kHugePage - 1);
}
#endif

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
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t top = mallinfo2().keepcost;  // the free chunk at the heap's top
  const std::uintptr_t top_start = end - std::min(top, end);
  const std::uintptr_t first = huge_page_above(top_start);
  if (end <= first) return false;
  if (madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE) != 0) return false;
  // The free top below `first` (up to 2 MiB, by where the heap starts) would serve the next blocks on small
  // pages: up to 300 faults of the torus's CLI job. A block that fills it, never freed, makes the free top
  // start at `first`; left untouched, its pages cost no memory. A chunk is its size rounded up to 16 bytes
  // plus a word of header, and both ends are 16-byte aligned.
  constexpr std::uintptr_t kMinSpacer = 64 << 10;
  if (first - top_start >= kMinSpacer) {
    static void* spacer = nullptr;  // held for the process's life
    if (!spacer) spacer = std::malloc(first - top_start - sizeof(std::size_t));
  }
  return true;
#else
  (void)bytes;
  return false;
#endif
}

#if defined(__GLIBC__) && defined(MADV_HUGEPAGE)
namespace {

//! The reserved range of the anonymous mapping that holds `at`: it and the anonymous mappings right after it
//! (glibc maps a thread arena's heap as one range, read-write up to its current size and inaccessible
//! beyond). {0, 0} when /proc/self/maps cannot tell.
std::pair<std::uintptr_t, std::uintptr_t> anonymous_range_of(std::uintptr_t at) {
  std::FILE* maps = std::fopen("/proc/self/maps", "r");
  if (!maps) return {0, 0};
  std::uintptr_t start = 0, end = 0;
  char line[512];
  while (std::fgets(line, sizeof line, maps)) {
    unsigned long lo = 0, hi = 0, offset = 0, inode = 0;
    char perms[8] = {}, device[16] = {}, path[2] = {};
    const int fields =
        std::sscanf(line, "%lx-%lx %7s %lx %15s %lu %1s", &lo, &hi, perms, &offset, device, &inode, path);
    const bool anonymous = fields == 6 && inode == 0;
    if (end == 0 && anonymous && lo <= at && at < hi)
      start = lo, end = hi;
    else if (end != 0 && anonymous && lo == end)
      end = hi;
    else if (end != 0)
      break;
  }
  std::fclose(maps);
  return {start, end};
}

//! Blocks a thread holds for its life, given back to its arena when it ends.
struct HeldBlocks {
  void* first_block = nullptr;  //!< the thread's first, which created its arena
  void* filler = nullptr;       //!< the rest of the arena's first 2 MiB page
  ~HeldBlocks() {
    std::free(filler);
    std::free(first_block);
  }
};

}  // namespace
#endif

bool thread_heap_on_huge_pages() {
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  // A thread's first block creates its arena. With the top pad of keep_freed_memory_for_reuse the arena's
  // whole 64 MiB range is read-write from the start, so every 2 MiB page of it can be used, except the
  // first: the arena's header is written at once, which maps that one in small pages. A block held for the
  // thread's life fills the rest of it (untouched pages cost no memory), so the next blocks come from above.
  static thread_local HeldBlocks held;
  if (held.first_block) return false;
  held.first_block = std::malloc(64);
  if (!held.first_block) return false;
  const auto at = reinterpret_cast<std::uintptr_t>(held.first_block);
  const auto [start, end] = anonymous_range_of(at);
  const std::uintptr_t first = huge_page_above(at);
  if (start == 0 || end <= first + kHugePage) return false;
  if (madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE) != 0) return false;
  constexpr std::uintptr_t kSlack = 256;  // chunk headers and alignment
  if (first - at > kSlack) held.filler = std::malloc(first - at - kSlack);
  return true;
#else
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
