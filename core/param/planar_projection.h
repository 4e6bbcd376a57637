#pragma once
//! Planar charts laid flat by projection. A chart whose triangles all lie in one plane (CAD faces, boxes,
//! floors) needs no solver: projecting it orthogonally onto that plane is an isometry, so every free-boundary
//! method's optimum is exactly that (up to a rigid motion), and points at one 3D position get bit-identical
//! UVs, so the two sides of a cut through the plane stay joined in the texture.

#include <optional>

#include "mesh/chart.h"

namespace unfold {

//! Triangles may turn this far (degrees) from the chart's mean normal and still count as planar: a tilt of
//! 0.5 degrees stretches by 1/cos = 1.00004 at most.
inline constexpr double kPlanarDegrees = 0.5;

//! True when every triangle of the chart with a normal lies within max_degrees of the chart's area-weighted
//! mean normal (orientation as the triangles wind), and the chart has area.
bool is_planar(const Chart& chart, double max_degrees = kPlanarDegrees);

//! The chart projected onto the plane of its mean normal, counter-clockwise where the triangles wind
//! counter-clockwise about that normal, in 3D length units; nothing when the chart is not planar.
std::optional<ChartUv> project_planar(const Chart& chart, double max_degrees = kPlanarDegrees);

}  // namespace unfold
