// BLAS and LAPACK, loaded on first use. CHOLMOD and UMFPACK are linked from their static archives (see the
// root CMakeLists.txt) and call these routines only inside supernodal factorizations of large charts and the
// fixed-boundary LU; a small job never does. Linking libblas.so.3 made every process load OpenBLAS at start
// (16k relocations, its thread and buffer set-up): 3.5 ms of the 7.6 ms `unfold` took to start.
//
// Each routine below has the Fortran-style signature cholmod_blas.h declares, and forwards to the same
// symbol in the system's libblas.so.3 or liblapack.so.3 (Debian's alternatives: OpenBLAS, as before),
// opened with dlopen on the first call. A missing library is an installation error with no way back from
// inside a factorization: it is reported on stderr and the process aborts.
#include "param/lazy_blas.h"

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>

namespace {

void* open_library(const char* name) {
  void* handle = ::dlopen(name, RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    std::fprintf(stderr, "unfold: cannot load %s, which sparse factorizations need: %s\n", name, ::dlerror());
    std::abort();
  }
  return handle;
}

//! A threaded OpenBLAS (openblas-pthread, which scripts/install-deps.sh installs, or openmp) locks its work
//! buffers, so it may be called from several threads; its serial build (0.3.21, without USE_LOCKING) shares
//! them, and so may any other BLAS as far as we know. A threaded OpenBLAS is held to one thread: the charts
//! and the server's jobs are the parallelism, and a BLAS that splits its sums between threads would change
//! the result's bits with the number of cores. It starts its workers when loaded; with one thread it never
//! needs them again, so they are stopped. (They inherit the loading thread's signal mask: in the server,
//! whose threads all block the stop signals, no SIGTERM can land on one.)
bool configure_openblas(void* handle) {
  using GetParallel = int (*)();
  using SetThreads = void (*)(int);
  using Shutdown = int (*)();
  const auto get_parallel = reinterpret_cast<GetParallel>(::dlsym(handle, "openblas_get_parallel"));
  const auto set_threads = reinterpret_cast<SetThreads>(::dlsym(handle, "openblas_set_num_threads"));
  const auto shutdown = reinterpret_cast<Shutdown>(::dlsym(handle, "blas_thread_shutdown_"));
  if (!get_parallel || !set_threads || get_parallel() == 0) return false;
  set_threads(1);
  if (shutdown) shutdown();
  return true;
}

struct Blas {
  void* handle = nullptr;
  bool concurrent = false;  //!< see configure_openblas
};

const Blas& blas_library() {
  static const Blas library = [] {
    Blas b;
    b.handle = open_library("libblas.so.3");
    b.concurrent = configure_openblas(b.handle);
    return b;
  }();
  return library;
}

void* blas() { return blas_library().handle; }

void* lapack() {
  static void* const handle = open_library("liblapack.so.3");
  return handle;
}

template <class Fn>
Fn resolve(void* library, const char* symbol) {
  void* address = ::dlsym(library, symbol);
  if (!address) {
    std::fprintf(stderr, "unfold: the BLAS/LAPACK library lacks %s: %s\n", symbol, ::dlerror());
    std::abort();
  }
  return reinterpret_cast<Fn>(address);
}

using C = char*;
using I = int*;
using D = double*;

}  // namespace

bool unfold::blas_allows_concurrent_calls() { return blas_library().concurrent; }

// One forwarding routine: `library` is blas() or lapack(); PARAMS and ARGS are the parameter list and the
// argument names. The function pointer is resolved once (a thread-safe static).
#define UNFOLD_LAZY_ROUTINE(library, name, params, args)                        \
  extern "C" void name params {                                                 \
    static const auto routine = resolve<void(*) params>(library(), #name);      \
    routine args;                                                               \
  }

UNFOLD_LAZY_ROUTINE(blas, dgemm_, (C ta, C tb, I m, I n, I k, D al, D a, I lda, D b, I ldb, D be, D c, I ldc),
                    (ta, tb, m, n, k, al, a, lda, b, ldb, be, c, ldc))
UNFOLD_LAZY_ROUTINE(blas, zgemm_, (C ta, C tb, I m, I n, I k, D al, D a, I lda, D b, I ldb, D be, D c, I ldc),
                    (ta, tb, m, n, k, al, a, lda, b, ldb, be, c, ldc))
UNFOLD_LAZY_ROUTINE(blas, dgemv_, (C t, I m, I n, D al, D a, I lda, D x, I incx, D be, D y, I incy),
                    (t, m, n, al, a, lda, x, incx, be, y, incy))
UNFOLD_LAZY_ROUTINE(blas, zgemv_, (C t, I m, I n, D al, D a, I lda, D x, I incx, D be, D y, I incy),
                    (t, m, n, al, a, lda, x, incx, be, y, incy))
UNFOLD_LAZY_ROUTINE(blas, dger_, (I m, I n, D al, D x, I incx, D y, I incy, D a, I lda),
                    (m, n, al, x, incx, y, incy, a, lda))
UNFOLD_LAZY_ROUTINE(blas, zgeru_, (I m, I n, D al, D x, I incx, D y, I incy, D a, I lda),
                    (m, n, al, x, incx, y, incy, a, lda))
UNFOLD_LAZY_ROUTINE(blas, dsyrk_, (C u, C t, I n, I k, D al, D a, I lda, D be, D c, I ldc),
                    (u, t, n, k, al, a, lda, be, c, ldc))
UNFOLD_LAZY_ROUTINE(blas, zherk_, (C u, C t, I n, I k, D al, D a, I lda, D be, D c, I ldc),
                    (u, t, n, k, al, a, lda, be, c, ldc))
UNFOLD_LAZY_ROUTINE(blas, dtrsm_, (C s, C u, C t, C d, I m, I n, D al, D a, I lda, D b, I ldb),
                    (s, u, t, d, m, n, al, a, lda, b, ldb))
UNFOLD_LAZY_ROUTINE(blas, ztrsm_, (C s, C u, C t, C d, I m, I n, D al, D a, I lda, D b, I ldb),
                    (s, u, t, d, m, n, al, a, lda, b, ldb))
UNFOLD_LAZY_ROUTINE(blas, dtrsv_, (C u, C t, C d, I n, D a, I lda, D x, I incx), (u, t, d, n, a, lda, x, incx))
UNFOLD_LAZY_ROUTINE(blas, ztrsv_, (C u, C t, C d, I n, D a, I lda, D x, I incx), (u, t, d, n, a, lda, x, incx))
UNFOLD_LAZY_ROUTINE(lapack, dpotrf_, (C u, I n, D a, I lda, I info), (u, n, a, lda, info))
UNFOLD_LAZY_ROUTINE(lapack, zpotrf_, (C u, I n, D a, I lda, I info), (u, n, a, lda, info))
