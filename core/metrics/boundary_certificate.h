#pragma once
//! A proof, from the boundary alone, that no two triangles of a UV layout overlap. With every triangle of one
//! orientation, the number of triangles covering a UV point is the winding number of the boundary's image
//! around it (degree theory). When the boundary loops are simple and disjoint, that number is largest just
//! inside a chart's outline (a loop wound the triangles' way), and it is 1 there when the other loops wind 0
//! times around the outline (it lies outside every other chart, or in a hole of one): then no point is
//! covered twice. Checking the boundary costs its O(sqrt n) edges per chart, not the O(n) triangle pairs of the
//! exact search, which it spares in the common case; whenever a check is not certain (a crossing, a near-touch,
//! a non-manifold edge or vertex) it says so and the caller runs the exact search, so the answer never
//! changes.

#include <Eigen/Core>
#include <span>

#include "mesh/mesh.h"

namespace unfold::metrics_detail {

//! True only when the boundary proves that no two of `triangles` overlap in `uv` (one chart or many: vertices
//! shared by index make the charts). Preconditions: every triangle has non-zero UV area and the same
//! orientation (`positive`: counter-clockwise), indices in range.
bool boundary_proves_no_overlap(std::span<const Triangle> triangles, std::span<const Eigen::Vector2d> uv,
                                bool positive);

//! The same proof with the vertices at exactly one UV point made one, whatever their indices. An input whose
//! vertices are split for its normals (a CAD part's creases) keeps both copies inside a chart at one UV, and
//! by index the proof sees a boundary along every such crease, touching itself. Merging them changes no
//! covering number (the boundary's image in the plane is the same chain), so the proof stays sound.
bool boundary_at_one_uv_proves_no_overlap(std::span<const Triangle> triangles,
                                          std::span<const Eigen::Vector2d> uv, bool positive);

}  // namespace unfold::metrics_detail
