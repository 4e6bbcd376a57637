// The executables' malloc settings take effect: a freed block of a few MiB is reused, not unmapped, the
// reserved heap range asks for huge pages, and a thread that faulted its heap in reuses those pages.
#include "common/heap_tuning.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/resource.h>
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

//! Whether the kernel backs every anonymous mapping with huge pages (a fresh arena then takes a few faults).
bool huge_pages_always() {
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(mode, line);
  return line.find("[always]") != std::string::npos;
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
#endif

}  // namespace
}  // namespace unfold
