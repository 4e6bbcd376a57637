#pragma once
//! Joining intrinsically flat charts (internal header of segment). Growth bounds how far a chart's normals
//! turn, so a developable surface (a CAD part's cylinder, cone or fillet between planes) comes out as several
//! charts, though it unrolls with no distortion at all. A surface is intrinsically flat where the angles
//! around each of its inner vertices sum to 2 pi: such charts are joined across edges that are not hard,
//! while the joined chart stays a compact disc, and unroll isometrically.

#include <cstdint>
#include <vector>

#include "mesh/topology.h"

namespace unfold {

//! chart_of: per face, its chart id (kNone for degenerate faces); ids below chart_count.
//! Adjacent charts are tried as edges between them come up in face order, each pair of (joined) charts once;
//! two are given one id (the lower) when
//! - no edge between them has a dihedral angle above hard_angle (degrees);
//! - the joined chart's total curvature, the sum over its inner vertices of |2 pi - angle sum|, stays within
//!   max_curvature (radians); a vertex is inner when it is on no boundary edge and every face around it is
//!   in the chart;
//! - the joined chart is a disc: the two are discs that meet along one simple path, and no edge twice;
//! - its perimeter^2 / area (3D) is at most 18 or that of one of the two (see kCompact).
//! Returns how many joins were made.
std::size_t join_flat_charts(const Topology& topology, std::vector<FaceIndex>& chart_of,
                             std::uint32_t chart_count, double max_curvature, double hard_angle);

}  // namespace unfold
