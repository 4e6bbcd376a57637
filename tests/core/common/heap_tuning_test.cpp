// The executables' malloc settings take effect: a freed block of a few MiB is reused, not unmapped.
#include "common/heap_tuning.h"

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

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
#endif

}  // namespace
}  // namespace unfold
