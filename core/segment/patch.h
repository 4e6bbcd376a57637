#pragma once
//! A set of Topology faces re-indexed locally (faces 0..n-1 in input order, vertices in first-seen order,
//! links only inside the set), so per-chart work needs no arrays the size of the whole mesh (internal
//! header).

#include <span>
#include <vector>

#include "common/result.h"
#include "mesh/topology.h"
#include "segment/disc_rule.h"

namespace unfold {

struct Patch {
  std::vector<FaceIndex> faces;            //!< local face -> Topology face
  std::vector<VertexIndex> vertices;       //!< local vertex -> welded vertex
  std::vector<Triangle> triangles;         //!< local vertex indices, Topology orientation
  std::vector<disc_rule::Links> neighbor;  //!< local face across each edge, kNone outside the set or unlinked
};

//! Errors (invalid_argument): a face out of range, degenerate, or listed twice.
Result<Patch> make_patch(const Topology& topology, std::span<const FaceIndex> faces);

}  // namespace unfold
