#pragma once
//! Lays a flat metric out in the plane: given a length for every edge of every triangle (lengths that satisfy
//! the triangle inequality and whose angle sums are 2pi at interior vertices), places the triangles one by
//! one, breadth-first across edges from triangle 0 in a fixed order. Each triangle's corner angles come from
//! its three lengths; edge directions are carried across shared edges (angles add, so rounding grows only
//! linearly with the breadth-first depth: ~1e-10 relative on a 1M-triangle disc) and each new vertex is put
//! at a placed neighbour plus its edge length along that direction. (Placing a vertex from the two positions
//! of its base edge instead amplifies rounding exponentially: relative edge errors of 1e+2 at 180k
//! triangles.) Exact for a flat metric up to that rounding; for a metric that is not flat the layout still
//! succeeds but edges reached by two routes disagree. Used by the intrinsic methods (cetm, circle_patterns),
//! which compute lengths first and coordinates last.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"

namespace unfold {

//! lengths[t][k] is the length of edge (t[k], t[(k+1)%3]) of chart triangle t. Triangles keep their
//! orientation (counter-clockwise in UV). Vertices used by no triangle go to the origin.
//! Preconditions (checked): one length triple per triangle, all finite and positive and satisfying the
//! triangle inequality strictly (unprocessable otherwise), indices in range, the triangles edge-connected
//! and manifold (a disc or any orientable connected surface piece; unprocessable otherwise).
Result<std::vector<Eigen::Vector2d>> layout_from_lengths(const Chart& chart,
                                                         const std::vector<std::array<double, 3>>& lengths,
                                                         RunContext& run);

}  // namespace unfold
