#pragma once
//! Tutte's embedding (uniform weights): boundary fixed to a convex shape, interior vertices at the average
//! of their neighbours. Guaranteed flip-free on a disc (Tutte 1963), at the price of area and angle
//! distortion. The boundary shape and its parameterization are shared with `floater` and `harmonic`.

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

enum class BoundaryShape {
  circle,  //!< boundary vertices on the unit circle
  square,  //!< boundary vertices on the unit square's perimeter (corners at the four quarter points)
};
//! Both shapes are arc-length parameterized from the boundary vertex with the smallest index. On the square the
//! corners are the boundary vertices nearest to the quarter points of the boundary's length, each side then by
//! arc length. The flip-free guarantee is unconditional on the circle; on the square it needs no interior edge
//! between two boundary vertices of the same side (e.g. an "ear" triangle whose tip is not a corner), which
//! would give a zero-area UV triangle (Floater 2003's condition for non-strictly convex boundaries).

struct TutteOptions {
  BoundaryShape boundary = BoundaryShape::circle;  //!< the convex shape the boundary is fixed to
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! Preconditions (checked): chart is a disc (one boundary loop) with >= 1 triangle.
Result<ChartUv> tutte(const Chart& chart, const TutteOptions& options, RunContext& run);

}  // namespace unfold
