#pragma once
//! Cutting one connected component into a topological disc (internal header). The cut is a graph of mesh
//! edges: shortest paths joining the cone vertices of a closed genus-0 surface (so it flattens as one chart
//! with its distortion gathered at the cones), plus whatever topology requires (handles, extra boundary
//! loops), found as the edges a spanning tree of the faces does not cross, with dangling branches pruned.

#include <cstdint>
#include <span>
#include <vector>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/topology.h"

namespace unfold {

struct ComponentCut {
  //! Half-edges 3 * face + i (Topology faces, both halves of each cut edge), sorted; empty for a disc.
  std::vector<std::uint32_t> half_edges;
  std::uint32_t cones = 0;  //!< cone vertices the cut passes through (closed genus-0 components only)
  int euler = 0;            //!< Euler characteristic of the component before the cut (1 for a disc)
};

//! The cut that makes the component a disc. `faces`: one connected component (through topology.neighbor),
//! sorted, no degenerate face. `cones`: how many cone vertices a closed genus-0 component gets (>= 2).
Result<ComponentCut> cut_to_disc(const Topology& topology, std::span<const FaceIndex> faces, int cones,
                                 RunContext& run);

}  // namespace unfold
