// The executables' malloc settings take effect: a freed block of a few MiB is reused, not unmapped, the
// reserved heap range asks for huge pages and the next blocks come from them, a thread that faulted its heap
// in reuses those pages, and a thread's arena can be on huge pages too.
#include "common/heap_tuning.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdint>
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

TEST(HeapTuning, TheHeapsFreeTopStartsOnAHugePage) {
  ASSERT_TRUE(keep_freed_memory_for_reuse(std::size_t{1} << 30));
  if (!reserve_heap_on_huge_pages(std::size_t{64} << 20)) GTEST_SKIP() << "no huge pages on this kernel";
  // The blocks below the first 2 MiB boundary of the free top would be on small pages: a held block fills
  // them, unless they are too few to matter (64 KiB).
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t top_start = end - mallinfo2().keepcost;
  const std::uintptr_t below_boundary = (-top_start) % (std::uintptr_t{2} << 20);
  EXPECT_LT(below_boundary, std::uintptr_t{64} << 10) << std::hex << top_start;
}

//! Minor page faults of the calling thread so far.
long thread_minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  return usage.ru_minflt;
}

//! Faults a fresh thread takes to allocate and write `bytes`, after fault_in_thread_heap(`warm`).
long faults_of_first_block(std::size_t warm, std::size_t bytes) {
  long faults = 0;
  std::thread thread([&] {
    if (warm > 0) fault_in_thread_heap(warm);
    const long before = thread_minor_faults();
    auto* block = static_cast<volatile char*>(std::malloc(bytes));  // volatile: the writes must happen
    for (std::size_t i = 0; block && i < bytes; i += 4096) block[i] = 1;
    faults = thread_minor_faults() - before;
    std::free(const_cast<char*>(block));
  });
  thread.join();
  return faults;
}

//! The kernel's transparent huge page mode: "always", "madvise" or "never" ("" when unknown).
std::string huge_page_mode() {
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(mode, line);
  const auto open = line.find('['), close = line.find(']');
  return open != std::string::npos && close > open ? line.substr(open + 1, close - open - 1) : "";
}

//! Whether the kernel backs every anonymous mapping with huge pages (a fresh arena then takes a few faults).
bool huge_pages_always() { return huge_page_mode() == "always"; }

//! The kernel's count of faults that wanted a huge page and got small ones (-1 when unknown).
long huge_page_fallbacks() {
  std::ifstream vmstat("/proc/vmstat");
  std::string key;
  for (long value = 0; vmstat >> key >> value;)
    if (key == "thp_fault_fallback") return value;
  return -1;
}

TEST(HeapTuning, AWarmedThreadHeapServesItsFirstBlocksWithoutFaults) {
  if (huge_pages_always())
    GTEST_SKIP() << "transparent huge pages are 'always': fresh arenas take few faults";
  ASSERT_TRUE(keep_freed_memory_for_reuse(std::size_t{1} << 30));
  constexpr std::size_t kBlock = std::size_t{4} << 20;  // 1,024 pages
  const long cold = faults_of_first_block(0, kBlock);
  const long warmed = faults_of_first_block(std::size_t{8} << 20, kBlock);
  EXPECT_GE(cold, 500);  // a fresh thread's arena faults its pages in on first touch (1,025 here)
  EXPECT_LE(warmed, cold / 10) << "cold " << cold;  // 0 here
}

TEST(HeapTuning, AThreadHeapOnHugePagesServesItsFirstBlocksWithFewFaults) {
  if (huge_page_mode() != "madvise") GTEST_SKIP() << "huge pages are not per range on this kernel";
  ASSERT_TRUE(keep_freed_memory_for_reuse(std::size_t{1} << 30));
  // Many small blocks, as a job allocates: the arena grows a little for each, and a 2 MiB page is used only
  // where the arena already covers it whole.
  constexpr std::size_t kBlocks = 1024, kBlock = 4000;  // about 1,000 small pages, 2 or 3 huge ones
  const long fallbacks = huge_page_fallbacks();
  bool advised = false;
  long faults = 0;
  std::thread thread([&] {
    advised = thread_heap_on_huge_pages();
    const long before = thread_minor_faults();
    std::vector<char*> blocks;
    for (std::size_t k = 0; k < kBlocks; ++k) {
      blocks.push_back(static_cast<char*>(std::malloc(kBlock)));
      if (blocks.back()) static_cast<volatile char*>(blocks.back())[kBlock - 1] = 1;  // must happen
    }
    faults = thread_minor_faults() - before;
    for (char* block : blocks) std::free(block);
  });
  thread.join();
  ASSERT_TRUE(advised);
  if (huge_page_fallbacks() != fallbacks) GTEST_SKIP() << "the kernel had no free huge page";
  EXPECT_LE(faults, 16);  // 1 here; 511 without the held block, 1,008 without the advice
}
#endif

}  // namespace
}  // namespace unfold
