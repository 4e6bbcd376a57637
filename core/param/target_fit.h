#pragma once
//! The global step of the local/global methods (ARAP, the ASAP-ARAP hybrid): given one 2x2 target L_t per
//! triangle, the UVs minimizing sum_t area_t |J_t - L_t|_F^2 with one vertex pinned. That is one Poisson
//! solve per UV coordinate with the cotangent Laplacian, factored once and reused by every iteration.
//! Internal to core/param.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstddef>
#include <functional>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "param/local_frames.h"
#include "param/sparse_solver.h"

namespace unfold {

class TargetFit {
 public:
  //! Keeps references to `chart` and `frames`: both must outlive this object.
  TargetFit(const Chart& chart, const std::vector<TriangleFrame>& frames);

  //! False when every used vertex is the pin (nothing to solve: a chart of one point).
  bool has_unknowns() const { return unknowns_.count > 0; }

  //! Factors the Laplacian; unprocessable when it is not positive definite (a disconnected chart).
  Status factor();

  //! Replaces every free UV by the best fit to `targets` (one per triangle); the pinned vertex keeps its UV.
  //! unprocessable when the solve produced non-finite UVs. Requires a successful factor().
  Status solve(const std::vector<Eigen::Matrix2d>& targets, std::vector<Eigen::Vector2d>& uv);

 private:
  const Chart& chart_;
  const std::vector<TriangleFrame>& frames_;
  FreeVertices unknowns_;
  Eigen::SparseMatrix<double> pinned_coupling_;  //!< the Laplacian's column of the pinned vertex
  SparseSpdSolver solver_;
};

//! The local step of a local/global method: one target per triangle for the UVs, and the energy
//! sum_t area_t |J_t - L_t|_F^2 they leave.
using LocalStep = std::function<double(const std::vector<Eigen::Vector2d>& uv, std::vector<Eigen::Matrix2d>& targets)>;

//! How the shared local/global loop runs.
struct LocalGlobalLoop {
  const char* name = "";  //!< the method, for progress and errors
  int iterations = 0;
  double tolerance = 0.0;  //!< stop when an iteration lowers the energy by less than this share
  bool preserve_area = false;
  //! When set: the flipped triangles of some UVs; a global step that flips more than the start had is undone
  //! and ends the loop.
  std::function<std::size_t(const std::vector<Eigen::Vector2d>&)> count_flips;
};

//! Alternates `local` and TargetFit from `start` (ARAP, the hybrid). ChartUv::residual is the final energy
//! over the chart's area; `energies` (if given) gets it after the start and after every iteration, and
//! `iterates` (if given) the UVs after every kept iteration, before any area rescaling.
//! Errors: unprocessable for a chart without area or non-finite UVs, those of TargetFit, cancellation.
Result<ChartUv> local_global(const Chart& chart, const std::vector<TriangleFrame>& frames,
                             std::vector<Eigen::Vector2d> start, const LocalStep& local,
                             const LocalGlobalLoop& loop, RunContext& run, std::vector<double>* energies,
                             std::vector<std::vector<Eigen::Vector2d>>* iterates = nullptr);

//! What local_global returns when run from `start` for `iterations` iterations, rebuilt from the energies and
//! iterates of a run at least that long (the same bits, without solving again).
Result<ChartUv> local_global_prefix(const Chart& chart, const std::vector<Eigen::Vector2d>& start,
                                    const std::vector<double>& energies,
                                    const std::vector<std::vector<Eigen::Vector2d>>& iterates, int iterations,
                                    const LocalGlobalLoop& loop);

}  // namespace unfold
