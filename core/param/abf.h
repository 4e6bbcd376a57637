#pragma once
//! Angle-based flattening, ABF++ (Sheffer, Lévy, Mogilnitsky, Bogomyakov 2005). The unknowns are the corner
//! angles: minimize sum over corners of (alpha - beta)^2 / beta^2, with beta the 3D angles (scaled at each
//! interior vertex so that they sum to 2 pi, then clamped to [1, 179] degrees), subject to: every triangle's
//! angles sum to pi, every interior vertex's angles sum to 2 pi, and the wheel (law of sines) condition
//! holds at every interior vertex. Newton steps on the Lagrangian with ABF++'s reduction: the diagonal block
//! (the energy's Hessian, as in the paper: the wheel terms' curvature is left out, which keeps the reduced
//! system positive definite) eliminated in closed form, then the triangle constraints, leaving a sparse SPD
//! Schur complement over the interior vertices, factored by CHOLMOD (analyzed once). A step is halved while
//! it would take an angle out of (0, pi). The UVs are then laid out from the angles (angle_layout.h): one
//! sparse solve with LSCM's structure, two pinned boundary vertices.
//!
//! Guarantees: once the constraints hold (to the tolerance) the angles, all in (0, pi), are those of a planar
//! triangulation and the layout reproduces them: no triangle flips, and planar and developable charts come
//! out exactly (up to a similarity). Does not guarantee: a boundary free of global overlaps; the lowest qc
//! (it minimizes relative angle errors, every corner alike, so on smooth charts its area-weighted qc mean is
//! within a fraction of a percent of LSCM's, either side; on rough charts it is far lower); convergence on
//! badly shaped input within max_iterations (linear near the solution, faster on smooth charts). When Newton
//! stops short of the tolerance the layout uses the best angles found (the smallest largest violation),
//! ChartUv::residual says how far they are from consistent, and that layout may flip.

#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct AbfOptions {
  //! At most this many Newton steps (>= 0; 0 lays out the optimal angles as they are).
  int max_iterations = 20;
  //! Stop when every constraint (triangle and vertex angle sums in radians, wheel conditions as sums of log
  //! sines) is below this in absolute value (>= 0).
  double tolerance = 1e-11;
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! The solved corner angles and what Newton did (what tests and diagnostics look at).
struct AbfAngles {
  std::vector<double> angles;  //!< angles[3f+k]: the angle at corner k of triangle f, in (0, pi)
  int iterations = 0;          //!< Newton steps done
  double residual = 0.0;       //!< largest absolute constraint violation of `angles`
};

//! The Newton solve alone, without the layout. Preconditions (checked): the chart is a disc (one boundary
//! loop) with >= 1 triangle of three distinct vertices, indices in range, finite positions; options in range.
Result<AbfAngles> abf_angles(const Chart& chart, const AbfOptions& options, RunContext& run);

//! ChartUv::iterations counts the Newton steps; ChartUv::residual is the largest absolute constraint
//! violation of the angles laid out (0 up to rounding once converged). unprocessable when the chart is not
//! a disc or a solve fails or produces non-finite angles, so that the caller's quality gate can fall back.
Result<ChartUv> abf(const Chart& chart, const AbfOptions& options, RunContext& run);

}  // namespace unfold
