#include "param/sparse_solver.h"

#include <omp.h>

#include <string>

#include "param/cholmod_factor.h"

namespace unfold {

struct SparseSpdSolver::Impl {
  Cholmod llt;
  bool factored = false;
  Eigen::Index analyzed_rows = -1;  //!< size of the last analyzed pattern, -1 when none
};

SparseSpdSolver::SparseSpdSolver() : impl_(std::make_unique<Impl>()) {
  // CHOLMOD chooses: simplicial for the many small and middling charts (no BLAS, so no lock:
  // cholmod_factor.h), supernodal for the few big ones. Both LL': LDL' would also factor indefinite matrices
  // without a word.
  impl_->llt.setMode(Eigen::CholmodAuto);
  cholmod_common& common = impl_->llt.cholmod();
  common.final_asis = 0;
  common.final_ll = 1;
  common.final_super = 1;
  common.print = 0;  // errors come back as values, not as text on stderr
  // AMD only: on mesh graphs METIS saves little fill (~5 % on a 1M-triangle disc) and costs seconds to order.
  common.nmethods = 1;
  common.method[0].ordering = CHOLMOD_AMD;
  common.postorder = 1;
}

SparseSpdSolver::~SparseSpdSolver() = default;

Status SparseSpdSolver::factor(const Eigen::SparseMatrix<double>& lower) {
  impl_->factored = false;
  impl_->analyzed_rows = -1;
  if (lower.rows() != lower.cols()) return fail(Errc::internal, "sparse solver: matrix is not square");
  if (lower.rows() == 0) return fail(Errc::internal, "sparse solver: empty matrix");
  cholmod_common& common = impl_->llt.cholmod();
  // One thread per job: the server's workers are the parallelism, and CHOLMOD's OpenMP threads on top of
  // them only oversubscribe the cores (1M-triangle torus: unfold 7.7 s with them, 6.0 s without).
  // CHOLMOD asks for a fixed num_threads in some regions, which only zero active levels overrides; both
  // calls set the same value for every job, so no job's setting can differ from another's.
  omp_set_num_threads(1);
  omp_set_max_active_levels(0);
  try {
    impl_->llt.analyzePattern(lower);
  } catch (const std::exception& e) {
    return fail(Errc::internal, std::string("sparse factorization failed: ") + e.what());
  }
  if (common.status < CHOLMOD_OK)
    return fail(Errc::internal, "CHOLMOD analysis failed (status " + std::to_string(common.status) + ")");
  impl_->analyzed_rows = lower.rows();
  return refactor(lower);
}

Status SparseSpdSolver::refactor(const Eigen::SparseMatrix<double>& lower) {
  if (impl_->analyzed_rows < 0 || lower.rows() != impl_->analyzed_rows || lower.cols() != lower.rows())
    return factor(lower);
  impl_->factored = false;
  cholmod_common& common = impl_->llt.cholmod();
  omp_set_num_threads(1);  // as in factor()
  omp_set_max_active_levels(0);
  try {
    const auto blas = blas_lock(impl_->llt);
    impl_->llt.factorize(lower);
  } catch (const std::exception& e) {
    return fail(Errc::internal, std::string("sparse factorization failed: ") + e.what());
  }
  if (common.status == CHOLMOD_NOT_POSDEF || impl_->llt.info() != Eigen::Success)
    return fail(Errc::unprocessable,
                "the chart's system is not positive definite (disconnected or degenerate chart?)");
  if (common.status < CHOLMOD_OK)
    return fail(Errc::internal, "CHOLMOD factorization failed (status " + std::to_string(common.status) + ")");
  impl_->factored = true;
  return {};
}

namespace {

// One body for one and several right-hand sides: Eigen hands both to cholmod_solve as a dense matrix.
template <typename Dense>
Result<Dense> solve_with(bool factored, Cholmod& llt, const Dense& b) {
  if (!factored) return fail(Errc::internal, "sparse solver: solve without a factorization");
  Dense x;
  try {
    const auto blas = blas_lock(llt);
    x = llt.solve(b);
  } catch (const std::exception& e) {
    return fail(Errc::internal, std::string("sparse solve failed: ") + e.what());
  }
  if (llt.info() != Eigen::Success || llt.cholmod().status < CHOLMOD_OK)
    return fail(Errc::internal, "CHOLMOD solve failed");
  return x;
}

}  // namespace

Result<Eigen::VectorXd> SparseSpdSolver::solve(const Eigen::VectorXd& b) {
  return solve_with(impl_->factored, impl_->llt, b);
}

Result<Eigen::MatrixXd> SparseSpdSolver::solve_columns(const Eigen::MatrixXd& b) {
  return solve_with(impl_->factored, impl_->llt, b);
}

}  // namespace unfold
