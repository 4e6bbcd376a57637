#pragma once
//! Eigen's CHOLMOD wrapper as the solvers here use it, and the lock its BLAS calls may need. CHOLMOD's
//! supernodal factorization and solve call BLAS; unless the BLAS may be called from several threads at once
//! (param/lazy_blas.h: a threaded OpenBLAS), they are serialized process-wide: OpenBLAS's serial build
//! shares its work buffers between threads, and two solves at once (two server jobs, or two charts of one
//! job) corrupt each other's factors and report them "not positive definite" (serialized, a 1.4M-triangle
//! scan lost 0.6 s of 9.4; a 1.4M-triangle torus, whose 24 charts are big, 3.8 s of 11.7). Simplicial
//! factors (no BLAS), ordering and analysis always run concurrently. The lock synchronizes a third-party
//! library, it holds no state: no result depends on it.

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>
#include <mutex>

namespace unfold {

//! Eigen's CHOLMOD wrapper, told whether the analysis chose a supernodal factor (the one that calls BLAS).
class Cholmod : public Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> {
 public:
  bool supernodal() const { return m_cholmodFactor != nullptr && m_cholmodFactor->is_super; }
};

//! Held around a factorization or solve of `llt`: the BLAS lock for a supernodal factor when the BLAS
//! needs one, nothing otherwise.
std::unique_lock<std::mutex> blas_lock(const Cholmod& llt);

}  // namespace unfold
