#pragma once
//! Scalable locally injective mappings (Rabinovich et al. 2017) on the symmetric Dirichlet energy
//! sum_t area_t (|J_t|_F^2 + |J_t^-1|_F^2), from a flip-free Tutte embedding (circle boundary). Each
//! iteration reweights a proxy |W_t (J_t - R_t)|^2 from the SVD of every Jacobian, solves the weighted least
//! squares (re-factored with CHOLMOD, the symbolic analysis done once), then line-searches towards that
//! solution: never past the first step where a triangle's signed area reaches zero, and backtracking until
//! the energy decreases. So the energy never increases and no triangle ever flips (the energy is infinite on
//! a flip). Free boundary: boundary vertices move too. Only local injectivity is guaranteed: the boundary may
//! overlap itself globally (a far-away part of the chart can land on another), which this method does not
//! prevent.

#include <Eigen/Core>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct SlimOptions {
  int iterations = 20;  //!< at most this many reweight/solve/line-search iterations (>= 0)
  //! Stop when an iteration lowers the energy by less than this fraction of the energy before it.
  double tolerance = 1e-5;
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform). A
  //! uniform scale keeps the map flip-free; the symmetric Dirichlet optimum is already close to that scale.
  bool preserve_area = true;
};

//! ChartUv::iterations counts the iterations done; ChartUv::residual is the final symmetric Dirichlet energy
//! divided by the chart's area, minus its minimum 4 (0 for an isometry), before any area rescaling.
//! Preconditions (checked): the chart is a disc (one boundary loop) with >= 1 triangle, indices in range.
Result<ChartUv> slim(const Chart& chart, const SlimOptions& options, RunContext& run);

//! The iterations alone, from a given start that must have no flipped or degenerate triangle (unprocessable
//! otherwise). When `energies` is set it receives the area-normalized energy of the start and after each
//! iteration (what tests and diagnostics look at).
Result<ChartUv> slim_from(const Chart& chart, std::vector<Eigen::Vector2d> start, const SlimOptions& options,
                          RunContext& run, std::vector<double>* energies = nullptr);

}  // namespace unfold
