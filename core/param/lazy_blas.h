#pragma once
//! BLAS and LAPACK for CHOLMOD and UMFPACK, loaded on first use (lazy_blas.cpp defines the routines they
//! call, forwarding to the system's libblas.so.3 and liblapack.so.3).

namespace unfold {

//! Opens the BLAS (once per process) and tells whether it may be called from several threads at once: a
//! threaded OpenBLAS, which is then held to one thread of its own, its idle workers stopped.
bool blas_allows_concurrent_calls();

}  // namespace unfold
