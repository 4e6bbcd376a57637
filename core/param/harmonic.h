#pragma once
//! Discrete harmonic map (Eck et al. 1995; Pinkall & Polthier 1993): boundary fixed to a convex shape (as for
//! `tutte`), arc-length parameterized, interior from the cotangent Laplacian, w_ij = (cot a + cot b) / 2 with
//! a, b the 3D angles opposite edge ij. Minimizes the Dirichlet energy for that boundary, so it is closer to
//! conformal than `tutte` or `floater`, and it reproduces linear functions on planar charts.
//!
//! NOT guaranteed flip-free: cotangent weights are negative where the angles opposite an edge sum to more
//! than pi (non-Delaunay edges, obtuse triangles of scans), and there the Tutte/Floater theorem no longer
//! applies; use `floater` when a flip is unacceptable. The system stays positive definite (it is the
//! Dirichlet energy), needle triangles get their weights scaled down as in `lscm`.

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "param/tutte.h"

namespace unfold {

struct HarmonicOptions {
  BoundaryShape boundary = BoundaryShape::circle;  //!< the convex shape the boundary is fixed to
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! Preconditions (checked): chart is a disc (one boundary loop) with >= 1 triangle.
Result<ChartUv> harmonic(const Chart& chart, const HarmonicOptions& options, RunContext& run);

}  // namespace unfold
