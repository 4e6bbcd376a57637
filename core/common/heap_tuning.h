#pragma once
//! Process start-up settings for the executables (unfold, unfold-server); the library itself never calls
//! them. glibc's malloc maps every block above 128 KiB on its own and unmaps it when it is freed, and it
//! trims the top of the heap back to the kernel. A job that builds and drops many big arrays therefore faults
//! in fresh pages again and again. On a 2-core VM a 1.4M-triangle torus took 10.6 s wall this way, and 8.4 s
//! with freed memory kept for reuse.

#include <cstddef>

namespace unfold {

//! Blocks up to 32 MiB come from the heap and are reused after a free, and the heap grows 256 MiB at a
//! time (untouched pages cost no memory). Up to `keep_bytes` of free memory stays at the heap's top: peak
//! RSS grew by about 10% on that job, and a long-running process keeps up to that much after a big job.
//! Returns false when the C library refused a setting, or is not glibc.
bool keep_freed_memory_for_reuse(std::size_t keep_bytes);

//! Grows the heap by `bytes` of address space now and asks the kernel to back that range with 2 MiB pages
//! (transparent huge pages, which Debian enables for ranges that ask): a first touch then maps 2 MiB in one
//! fault instead of 4 KiB. On a 2-core VM a fault took about 10 us, so a job's fresh memory cost more than
//! its work: 5 MiB of metrics grids took 12 ms to fault in, 0.5 ms on huge pages. Wall time of `unfold
//! local`: a 5k-triangle sphere 109 -> 88 ms, a 1.4M-triangle torus 11.4 -> 9.4 s; peak RSS unchanged.
//! Only the main heap: threads keep arenas of their own (one arena for all threads cost the torus 1.3 s of
//! lock contention while unfolding), see thread_heap_on_huge_pages. Call after keep_freed_memory_for_reuse.
//! Returns false when no range was advised (not glibc, no heap growth, or a kernel without huge pages).
bool reserve_heap_on_huge_pages(std::size_t bytes);

//! reserve_heap_on_huge_pages for the calling thread's own arena (its first 64 MiB), for a thread that is
//! idle until its first job. The CLI's helper thread took 400-570 faults in a torus job, 15 this way;
//! `unfold local` on the torus, with the main heap's blocks moved above its first 2 MiB boundary as well:
//! 65-68 -> 60-62 ms wall, peak RSS +2 MiB. Call after keep_freed_memory_for_reuse, once per thread.
//! Returns false when nothing was advised (not glibc, the thread shares the main arena, or a kernel
//! without huge pages).
bool thread_heap_on_huge_pages();

//! Faults in `bytes` of the calling thread's heap now, for a thread that is idle until its first job: the
//! block is allocated, a byte of each page written, and freed for the job to reuse (call after
//! keep_freed_memory_for_reuse, which keeps it). glibc gives each thread an arena of its own on small pages,
//! and a first touch costs about 9 us on a 2-core VM: a server's first job on each worker took 3,000-3,700
//! faults more than the next, about 30 ms on a request that takes 65 ms warm.
void fault_in_thread_heap(std::size_t bytes);

}  // namespace unfold
