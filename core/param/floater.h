#pragma once
//! Floater's mean-value coordinates (Floater 2003): boundary fixed to a convex shape (as for `tutte`),
//! interior vertices at the mean-value weighted average of their neighbours, w_ij = (tan(a/2) + tan(b/2)) /
//! |x_i - x_j| with a, b the 3D angles at i on either side of edge ij. The weights are positive whatever the
//! triangle shapes, so the map is guaranteed flip-free on a disc (Floater's theorem), and they reproduce
//! linear functions: a planar chart with its boundary at its own positions maps to itself. Less area and
//! angle distortion than Tutte's uniform weights. Needle corners are clamped (tan(a/2) in [1e-8, 1e8]) so
//! that every weight stays positive and finite. The weights are not symmetric: one sparse LU (UMFPACK) solve.

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "param/tutte.h"

namespace unfold {

struct FloaterOptions {
  BoundaryShape boundary = BoundaryShape::circle;  //!< the convex shape the boundary is fixed to
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! Preconditions (checked): chart is a disc (one boundary loop) with >= 1 triangle.
Result<ChartUv> floater(const Chart& chart, const FloaterOptions& options, RunContext& run);

}  // namespace unfold
