#pragma once
//! Wedge vertices of a patch: corners joined across linked edges that are not cut. Around a pinched
//! (non-manifold) vertex or along a cut, one welded vertex becomes several wedges, so the faces joined by
//! their wedges always form a manifold surface (internal header).

#include <cstdint>
#include <functional>
#include <vector>

#include "segment/patch.h"

namespace unfold {

//! The edge of local face g that runs from b to a (the twin of a->b), or -1.
int twin_edge(const Patch& patch, FaceIndex g, VertexIndex a, VertexIndex b);

//! Per corner 3 * f + k, the wedge it belongs to, numbered 0.. in order of first corner; `cut(f, i)` says
//! whether the linked edge i of local face f is a seam. `count` receives the number of wedges.
std::vector<std::uint32_t> wedge_of_corner(const Patch& patch, const std::function<bool(FaceIndex, int)>& cut,
                                           std::uint32_t& count);

}  // namespace unfold
