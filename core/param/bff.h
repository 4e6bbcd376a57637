#pragma once
//! Boundary first flattening (Sawhney & Crane 2017): a conformal flattening whose boundary is chosen first,
//! either as scale factors u (how much each boundary edge grows, log of the length ratio) or as exterior
//! angles k~ (how much the flat boundary turns at each vertex); the other follows from the discrete Yamabe
//! equation through the Dirichlet-to-Neumann map of the cotangent Laplacian L: with Omega the interior angle
//! defects and k the boundary's geodesic curvatures (pi minus the angle sum), a flat metric e^{2u} g has
//! L u = -Omega inside and k~ = k + (L u) on the boundary. The boundary polygon is built from k~ and the lengths
//! e^{(u_i+u_j)/2} l_ij (changed by the smallest amount that makes it close), and the interior is the
//! harmonic extension of both coordinates (cotangent weights, the polygon held fixed).
//!
//! Why the harmonic extension and not the paper's conjugate-harmonic one: it keeps the constructed boundary
//! exactly (a `disk` is a circle, a `rectangle` has straight sides, prescribed angles are met to rounding),
//! and it reuses the one factorization of the interior block L_II that the Dirichlet-to-Neumann map needs;
//! the conjugate extension moves the boundary and needs a second factorization of the full Laplacian. On
//! smooth patches its angle distortion matches LSCM's (qc mean within 0.3 %, see
//! tests/core/param/bff_test.cpp).
//!
//! Guarantees: one sparse Cholesky factorization of L_II (CHOLMOD) and, for `disk`, `rectangle` and
//! prescribed angles, one of L with a vertex pinned (the Neumann-to-Dirichlet map); planar and developable
//! charts come out isometric (up to the scale of preserve_area); with `free` the boundary keeps its 3D edge
//! lengths up to the closure change (u = 0: minimal area distortion among these maps); `disk` puts every
//! boundary vertex on one circle, `rectangle` on four straight sides meeting at right angles. Does NOT
//! guarantee: no flips (cotangent weights can be negative on obtuse triangles, and a prescribed boundary far
//! from the chart's own may fold), nor that a free boundary stays simple on strongly curved charts (it may
//! self-overlap); the quality gate catches both.

#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

//! The boundary shape of `bff`.
enum class BffBoundary {
  free,       //!< u = 0 on the boundary: the boundary keeps its lengths, least area distortion
  disk,       //!< the boundary on a circle (exterior angles from the flattened boundary lengths, iterated)
  rectangle,  //!< four corners turning pi/2, straight sides (fewer than 4 boundary vertices: as disk)
};

struct BffOptions {
  //! The shape of the flattened boundary; rectangle corners are the boundary vertices nearest the quarter
  //! points of the 3D boundary length, measured from the boundary vertex with the smallest index.
  BffBoundary boundary = BffBoundary::free;
  //! Scale the result so that its UV area equals the chart's 3D area (texel density is then uniform).
  bool preserve_area = true;
};

//! Preconditions (checked): chart is a disc (one boundary loop) with >= 1 triangle. One triangle is laid out
//! isometrically. iterations = the solves of the boundary problem (1 for free, more for disk), residual = the
//! largest relative residual of the sparse solves.
Result<ChartUv> bff(const Chart& chart, const BffOptions& options, RunContext& run);

//! What `BffBoundaryData::values` prescribes at each boundary vertex.
enum class BffData {
  scale_factors,    //!< u_i: boundary edge ij gets length e^{(u_i + u_j)/2} l_ij (before closing the curve)
  exterior_angles,  //!< k~_i: the turn of the flat boundary at vertex i; they must sum to 2 pi
};

//! Prescribed boundary data, one value per chart vertex (only boundary vertices are read), so the caller
//! need not know the loop's order.
struct BffBoundaryData {
  BffData kind = BffData::scale_factors;
  std::vector<double> values;  //!< size chart.positions.size(), finite at boundary vertices
};

//! The general entry point: BFF with the boundary data given. invalid_argument when values has the wrong
//! size, a boundary value is not finite, or exterior angles do not sum to 2 pi within 1e-6 (the rest of the
//! difference is spread evenly over the boundary vertices). Scale factors are met up to the closure change
//! of the lengths (exactly when they describe a closed polygon, e.g. u constant on a planar chart).
Result<ChartUv> bff_with_boundary(const Chart& chart, const BffBoundaryData& data, bool preserve_area,
                                  RunContext& run);

//! An interior vertex of the chart where the flat metric is to have a cone of this angle defect
//! (2 pi minus its cone angle; pi/2 for the corner of a cube's flattening).
struct BffCone {
  VertexIndex vertex = 0;
  double angle_defect = 0.0;
};

//! Cone singularities (the paper's section 5), first step: the scale factors u, one per chart vertex, of the
//! metric that is flat except at the cones, with u = boundary_u on the boundary (empty: 0):
//! L_II u_I = Omega~_I - Omega_I - L_IB u_B, Omega~ the cone defects. The caller cuts the chart from every
//! cone to the boundary (so that the cones become boundary vertices) and flattens the cut chart with
//! bff_with_boundary(scale_factors = u carried over to the cut chart's vertices). invalid_argument when a
//! cone is out of range or on the boundary, or boundary_u has the wrong size.
Result<std::vector<double>> bff_cone_scale_factors(const Chart& chart, const std::vector<BffCone>& cones,
                                                   const std::vector<double>& boundary_u, RunContext& run);

}  // namespace unfold
