#pragma once
//! Joining coplanar charts (internal header of segment). Region growing keeps every chart a disc, so a flat
//! face with holes (a CAD plate, a nut's end face, a floor around pillars) comes out as several charts.
//! Joined into one and cut to a disc, it is laid flat by projection (param/planar_projection.h) with the two
//! sides of each cut on the same UVs: fewer charts, no visible seam, and the holes' texels free for other
//! charts.

#include <cstdint>
#include <vector>

#include "mesh/topology.h"

namespace unfold {

//! chart_of: per face, its chart id (kNone for degenerate faces); ids below chart_count. Charts that are
//! planar (every face within max_degrees of the chart's area-weighted mean normal) and share an edge are
//! given one id when the joined chart stays planar in that sense. Returns, per chart id, 1 when the chart
//! with that id is planar.
std::vector<std::uint8_t> join_coplanar_charts(const Topology& topology, std::vector<FaceIndex>& chart_of,
                                               std::uint32_t chart_count, double max_degrees);

}  // namespace unfold
