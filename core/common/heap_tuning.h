#pragma once
//! Process start-up setting for the executables (unfold, unfold-server); the library itself never calls it.
//! glibc's malloc maps every block above 128 KiB on its own and unmaps it when it is freed, and it trims
//! the top of the heap back to the kernel. A job that builds and drops many big arrays therefore faults in
//! fresh pages again and again. On a 2-core VM a 1.4M-triangle torus took 10.6 s wall this way, and 8.4 s
//! with freed memory kept for reuse.

#include <cstddef>

namespace unfold {

//! Blocks up to 32 MiB come from the heap and are reused after a free, and the heap grows 256 MiB at a
//! time (untouched pages cost no memory). Up to `keep_bytes` of free memory stays at the heap's top: peak
//! RSS grew by about 10% on that job, and a long-running process keeps up to that much after a big job.
//! Returns false when the C library refused a setting, or is not glibc.
bool keep_freed_memory_for_reuse(std::size_t keep_bytes);

}  // namespace unfold
