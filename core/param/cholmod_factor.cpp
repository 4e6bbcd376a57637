#include "param/cholmod_factor.h"

#include "param/lazy_blas.h"

namespace unfold {
namespace {

std::mutex& blas_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

std::unique_lock<std::mutex> blas_lock(const Cholmod& llt) {
  if (!llt.supernodal() || blas_allows_concurrent_calls()) return {};
  return std::unique_lock(blas_mutex());
}

}  // namespace unfold
