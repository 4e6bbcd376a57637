#pragma once
//! As-rigid-as-possible parameterization (Liu et al. 2008, "A local/global approach to mesh
//! parameterization"): minimizes sum_t area_t |J_t - R_t|_F^2 over the UVs and one rotation R_t per triangle,
//! from an LSCM start. Local step: R_t is the rotation closest to J_t (2x2 polar decomposition). Global step:
//! one Poisson solve with the cotangent Laplacian, whose factorization is computed once and reused by every
//! iteration. Free boundary; one vertex is held fixed to remove the translation. The energy never increases
//! from one iteration to the next. Exact on planar and developable charts (a rigid motion, no rescaling).
//! Flips are not prevented: use `slim` when they must not happen.

#include <Eigen/Core>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct ArapOptions {
  int iterations = 20;  //!< at most this many local/global iterations (>= 0; 0 returns the LSCM start)
  //! Stop when an iteration lowers the energy by less than this fraction of the energy before it.
  double tolerance = 1e-5;
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform). ARAP's
  //! own scale is already close to it; without this the result keeps ARAP's scale.
  bool preserve_area = true;
};

//! ChartUv::iterations counts the global solves done; ChartUv::residual is the final ARAP energy divided by
//! the chart's area (0 for an isometry), before any area rescaling. Preconditions (checked): chart.triangles
//! non-empty, indices in range; the chart is connected.
Result<ChartUv> arap(const Chart& chart, const ArapOptions& options, RunContext& run);

//! The iterations alone, from a given start (one UV per chart vertex). When `energies` is set it receives the
//! area-normalized energy of the start and after each iteration (what tests and diagnostics look at).
Result<ChartUv> arap_from(const Chart& chart, std::vector<Eigen::Vector2d> start, const ArapOptions& options,
                          RunContext& run, std::vector<double>* energies = nullptr);

}  // namespace unfold
