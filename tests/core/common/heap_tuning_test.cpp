// The executables' malloc settings take effect: a freed block of a few MiB is reused, not unmapped, and
// the reserved heap range asks for huge pages.
#include "common/heap_tuning.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace unfold {
namespace {

#if defined(__GLIBC__)
TEST(HeapTuning, FreedBlocksStayInTheHeapForReuse) {
  ASSERT_TRUE(keep_freed_memory_for_reuse(std::size_t{1} << 30));
  constexpr std::size_t kBlock = std::size_t{8} << 20;  // above glibc's default 128 KiB mmap threshold
  const std::size_t mapped = mallinfo2().hblkhd;          // bytes in blocks mapped on their own
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlock);
  EXPECT_EQ(mallinfo2().hblkhd, mapped);  // served from the heap, not by a mapping of its own
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, kBlock);  // kept free in the heap, not returned to the kernel
}

//! The VmFlags lines of the [heap] mappings in /proc/self/smaps (an madvise splits the heap in two).
std::string heap_vm_flags() {
  std::ifstream smaps("/proc/self/smaps");
  std::string flags;
  bool in_heap = false;
  for (std::string line; std::getline(smaps, line);) {
    if (line.find(" [heap]") != std::string::npos)
      in_heap = true;
    else if (line.rfind("VmFlags:", 0) == 0 && in_heap)
      flags += line + "\n", in_heap = false;  // its last line
  }
  return flags;
}

TEST(HeapTuning, TheReservedHeapAsksForHugePages) {
  ASSERT_TRUE(keep_freed_memory_for_reuse(std::size_t{1} << 30));
  if (!reserve_heap_on_huge_pages(std::size_t{64} << 20)) GTEST_SKIP() << "no huge pages on this kernel";
  const std::string flags = heap_vm_flags();
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;  // hg: madvised MADV_HUGEPAGE
}
#endif

}  // namespace
}  // namespace unfold
