#pragma once
//! Conformal equivalence of triangle meshes (Springborn, Schröder & Pinkall 2008). Unknowns: one log scale
//! factor u per vertex; the new edge lengths are l_ij e^{(u_i + u_j)/2} (a discrete conformal change of the
//! 3D metric). u minimizes a convex energy whose gradient is (target - current) angle sum per vertex and
//! whose Hessian is the cotangent Laplacian of the current metric: Newton's method with a backtracking line
//! search (a step is halved while a triangle inequality fails or the energy does not decrease) until every
//! interior angle sum is 2pi to `tolerance`. The flat metric is then laid out by layout_from_lengths.
//!
//! Boundary: Dirichlet, u = 0 at every boundary vertex, so boundary edges keep their 3D lengths and the
//! curvature of the interior moves onto the boundary's turning angles. (Keeping the boundary's 3D angle
//! sums instead has no solution on a curved chart: by Gauss-Bonnet the turning must absorb the curvature.)
//! Among conformal maps this one has the least area distortion in the sense of the paper (scale factor 1
//! along the boundary), and its angle distortion is that of any discrete conformal map: qc mean within a
//! fraction of a percent of LSCM's on smooth discs (see cetm_test).
//!
//! Guarantees: at convergence, interior angle sums are 2pi (so the layout is consistent: each edge has its
//! metric length from both sides) and a planar or developable chart maps to itself isometrically (u = 0 is
//! the solution). Does not guarantee: a flip-free or globally injective layout when the converged metric has
//! triangles whose layout overlaps (the metric itself never has degenerate triangles); convergence on charts
//! with needle triangles (Newton can stall there: an error, so the pipeline splits the chart).
//! Cost: a few Newton steps (2-3 on smooth discs), each one CHOLMOD factorization of the interior cotangent
//! Laplacian: 1M-triangle bump in 8.6-9.6 s against LSCM's 6.1-8.3 s on the same (loaded) machine.

#include <array>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

struct CetmOptions {
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
  //! At most this many Newton steps (each one sparse Cholesky factorization of the cotangent Laplacian).
  int max_iterations = 50;
  //! Stop when every interior vertex's angle sum is within this of 2pi (radians).
  double tolerance = 1e-10;
};

//! The flat metric before its layout: what cetm computes, exposed for tests and for other intrinsic methods.
struct CetmMetric {
  std::vector<double> u;                       //!< log scale factor per chart vertex (0 on the boundary)
  std::vector<std::array<double, 3>> lengths;  //!< per triangle, length of edge (t[k], t[(k+1)%3])
  int iterations = 0;                          //!< Newton steps taken
  double residual = 0.0;                       //!< max |2pi - angle sum| over interior vertices
};

//! The Newton solve alone. unprocessable when the chart is not a disc, has a degenerate 3D triangle (no
//! triangle inequality to start from), or Newton ends (stalled or out of iterations) with a residual above
//! sqrt(tolerance); between tolerance and sqrt(tolerance) the result is returned with that residual.
Result<CetmMetric> cetm_metric(const Chart& chart, const CetmOptions& options, RunContext& run);

//! ChartUv::iterations are Newton steps, ChartUv::residual the final max angle-sum error (radians).
//! Preconditions (checked): the chart is a disc (one boundary loop) with >= 1 triangle, indices in range,
//! options in range (max_iterations >= 0, tolerance > 0). One triangle is laid out isometrically.
Result<ChartUv> cetm(const Chart& chart, const CetmOptions& options, RunContext& run);

}  // namespace unfold
