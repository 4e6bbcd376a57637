#pragma once
//! A proof, from the boundary alone, that a chart's UV map has no overlapping triangles. With every triangle
//! of one orientation, the number of triangles covering a UV point is the winding number of the boundary's
//! image around it (degree theory). When the boundary loops are simple, disjoint, and only one of them winds
//! the triangles' way, that number is at most 1 everywhere: no two triangles overlap. Checking the boundary
//! costs its O(sqrt n) edges, not the O(n) triangle pairs of the exact search, which it spares in the common
//! case; whenever a check is not certain (a crossing, a near-touch, a non-manifold edge or vertex) it says so
//! and the caller runs the exact search, so the answer never changes.

#include <Eigen/Core>
#include <span>

#include "mesh/mesh.h"

namespace unfold::metrics_detail {

//! True only when the boundary proves that no two of `triangles` overlap in `uv`. Preconditions: every
//! triangle has non-zero UV area and the same orientation (`positive`: counter-clockwise), indices in range.
bool boundary_proves_no_overlap(std::span<const Triangle> triangles, std::span<const Eigen::Vector2d> uv,
                                bool positive);

}  // namespace unfold::metrics_detail
