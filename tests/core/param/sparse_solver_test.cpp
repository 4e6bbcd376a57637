// SparseSpdSolver: grid Laplacians shifted to be definite are solved, the same bits when many solvers of
// small and big systems run at once on several threads as when they run one after the other; shifted to be
// singular or indefinite they are refused.
#include "param/sparse_solver.h"

#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "param/lazy_blas.h"

namespace unfold {
namespace {

//! Lower triangle of the 5-point Laplacian of an n x n grid plus `shift` on the diagonal.
Eigen::SparseMatrix<double> grid_laplacian(int n, double shift) {
  std::vector<Eigen::Triplet<double>> entries;
  const auto id = [n](int i, int j) { return i * n + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      entries.emplace_back(id(i, j), id(i, j), 4.0 + shift);
      if (i + 1 < n) entries.emplace_back(id(i + 1, j), id(i, j), -1.0);
      if (j + 1 < n) entries.emplace_back(id(i, j + 1), id(i, j), -1.0);
    }
  Eigen::SparseMatrix<double> lower(n * n, n * n);
  lower.setFromTriplets(entries.begin(), entries.end());
  return lower;
}

//! Solves A x = b for b = (1, 2, 3, ...) and refactors once with the same pattern, as the iterative methods
//! do.
Eigen::VectorXd solve(int n, double shift) {
  SparseSpdSolver solver;
  EXPECT_TRUE(solver.factor(grid_laplacian(n, 1.0)));
  EXPECT_TRUE(solver.refactor(grid_laplacian(n, shift)));
  auto x = solver.solve(Eigen::VectorXd::LinSpaced(n * n, 1.0, double(n * n)));
  EXPECT_TRUE(x) << (x ? "" : x.error().message);
  return x ? *x : Eigen::VectorXd();
}

TEST(SparseSolver, SolvesTheSystem) {
  const auto lower = grid_laplacian(30, 0.5);
  const Eigen::VectorXd x = solve(30, 0.5);
  const Eigen::SparseMatrix<double> full = lower.selfadjointView<Eigen::Lower>();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(900, 1.0, 900.0);
  EXPECT_LT((full * x - b).norm(), 1e-10 * b.norm());
}

TEST(SparseSolver, RejectsMatricesThatAreNotPositiveDefinite) {
  for (double shift : {-4.0, -4.5, -6.0}) {  // singular, indefinite, negative definite
    SparseSpdSolver solver;
    const Status factored = solver.factor(grid_laplacian(10, shift));
    ASSERT_FALSE(factored) << "shift " << shift;
    EXPECT_EQ(factored.error().code, Errc::unprocessable) << "shift " << shift;
  }
}

TEST(SparseSolver, ConcurrentSolvesMatchSerialOnes) {
  // 160 x 160 (25,600 unknowns) is what CHOLMOD would factor supernodally, through BLAS, left to choose.
  const std::vector<std::pair<int, double>> systems = {{160, 0.01}, {8, 0.1}, {160, 0.02}, {8, 0.2},
                                                       {120, 0.03}, {8, 0.3}, {160, 0.04}, {8, 0.4}};
  std::vector<Eigen::VectorXd> serial;
  for (const auto& [n, shift] : systems) serial.push_back(solve(n, shift));
  for (int round = 0; round < 3; ++round) {
    std::vector<Eigen::VectorXd> parallel(systems.size());
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (std::size_t s = t; s < systems.size(); s += 4)
          parallel[s] = solve(systems[s].first, systems[s].second);
      });
    for (auto& thread : threads) thread.join();
    for (std::size_t s = 0; s < systems.size(); ++s) {
      ASSERT_EQ(parallel[s].size(), serial[s].size()) << "system " << s;
      EXPECT_TRUE(parallel[s] == serial[s]) << "system " << s << " round " << round;
    }
  }
}

//! Whether a shared library whose file name contains `name` is mapped into this process.
bool mapped(const std::string& name) {
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);)
    if (line.find(name) != std::string::npos) return true;
  return false;
}

// The BLAS is opened on the first supernodal factorization (param/lazy_blas.h), not at process start: a
// small system is factored without it. ctest runs each test in its own process (gtest_discover_tests),
// which starts without it: the executable does not link it.
TEST(SparseSolver, TheBlasIsLoadedOnlyByAFactorizationThatNeedsIt) {
  if (!std::ifstream("/proc/self/maps")) GTEST_SKIP() << "no /proc/self/maps";
  if (mapped("libblas")) GTEST_SKIP() << "an earlier test of this process factored a big system";
  EXPECT_GT(solve(8, 0.1).size(), 0);
  EXPECT_FALSE(mapped("libblas")) << "a small (simplicial) factorization loaded the BLAS";
  const Eigen::VectorXd x = solve(160, 0.01);
  const Eigen::SparseMatrix<double> full = grid_laplacian(160, 0.01).selfadjointView<Eigen::Lower>();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(160 * 160, 1.0, 160.0 * 160.0);
  EXPECT_LT((full * x - b).norm(), 1e-10 * b.norm());
  EXPECT_TRUE(mapped("libblas"));
  // scripts/install-deps.sh installs the threaded OpenBLAS, which takes concurrent calls.
  EXPECT_TRUE(blas_allows_concurrent_calls());
}

}  // namespace
}  // namespace unfold
