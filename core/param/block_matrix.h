#pragma once
//! A symmetric sparse matrix of 2x2 blocks with the sparsity of a chart's triangles: one block row per "node"
//! (a chart vertex that carries two unknowns), a block wherever two nodes share a triangle. The pattern and
//! the place of every triangle's blocks in the value array are computed once, so that systems re-assembled
//! at every iteration (ABF++'s Newton steps) cost no triplets, no sorting and no allocation, and their sums
//! run in triangle order (deterministic).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "mesh/chart.h"

namespace unfold::param_detail {

class TriangleBlockMatrix {
 public:
  //! `node[v]` is the block index of chart vertex v, or -1 when v has no unknowns; `nodes` is the number of
  //! blocks (node values are 0..nodes-1). Every triangle must have three distinct vertices. Both `chart` and
  //! `node` are referenced, not copied: they must outlive the matrix.
  TriangleBlockMatrix(const Chart& chart, const std::vector<std::int64_t>& node, std::int64_t nodes);

  //! Zeroes every value, keeping the pattern.
  void set_zero();

  //! Adds `block` to the coupling of corner k (block row) with corner m (block column) of triangle f;
  //! k == m adds to that corner's diagonal block (then `block` must be symmetric). Each unordered pair of
  //! corners is added once: the transpose goes to the other half implicitly. Corners without a node are
  //! skipped.
  void add(std::size_t f, int k, int m, const Eigen::Matrix2d& block);

  //! The lower triangle (column-major, compressed), as SparseSpdSolver wants it.
  const Eigen::SparseMatrix<double>& lower() const { return lower_; }

 private:
  const Chart& chart_;
  const std::vector<std::int64_t>& node_;
  Eigen::SparseMatrix<double> lower_;
  std::vector<std::int64_t> diagonal_;  //!< per node: positions of (0,0), (1,0), (1,1)
  std::vector<std::int64_t> edge_;      //!< per triangle edge 3f+e (corners e, e+1): 4 positions or -1
};

}  // namespace unfold::param_detail
