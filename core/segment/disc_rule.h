#pragma once
//! The move that keeps a growing region a topological disc, shared by segment and split_chart.
//! A face may join a region when it shares exactly one linked edge with it and its third vertex is new, or
//! exactly two linked edges whose remaining edge is not yet a region edge. Both moves keep V - E + F = 1 and
//! every vertex a single fan, so regions are discs by construction (internal header).

#include <array>
#include <span>

#include "mesh/topology.h"

namespace unfold::disc_rule {

using Links = std::array<FaceIndex, 3>;

//! True when some face of the region around vertex `a`, walking its fan from region face `start` through
//! linked region faces, contains vertex `c`. Requires consistent orientation of linked faces (as Topology
//! has).
template <class InRegion>
bool fan_contains(std::span<const Triangle> faces, std::span<const Links> neighbor, FaceIndex start,
                  VertexIndex a, VertexIndex c, InRegion in_region) {
  for (int direction = 0; direction < 2; ++direction) {
    FaceIndex face = start;
    while (true) {
      const Triangle& t = faces[face];
      if (t[0] == c || t[1] == c || t[2] == c) return true;
      const int i = t[0] == a ? 0 : t[1] == a ? 1 : 2;
      const FaceIndex next = neighbor[face][direction == 0 ? i : (i + 2) % 3];
      if (next == kNone || !in_region(next)) break;
      if (next == start) return false;  // a closed fan: every face around `a` was seen
      face = next;
    }
  }
  return false;
}

//! Whether adding `face` to a non-empty region keeps it a disc. in_region(g): g is in the region;
//! vertex_in(v): v is a vertex of the region.
template <class InRegion, class VertexIn>
bool keeps_disc(std::span<const Triangle> faces, std::span<const Links> neighbor, FaceIndex face,
                InRegion in_region, VertexIn vertex_in) {
  const Triangle& t = faces[face];
  bool linked[3];
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    const FaceIndex g = neighbor[face][i];
    linked[i] = g != kNone && in_region(g);
    k += linked[i];
  }
  if (k == 1) {
    const int i = linked[0] ? 0 : linked[1] ? 1 : 2;
    return !vertex_in(t[(i + 2) % 3]);
  }
  if (k == 2) {
    const int j = !linked[0] ? 0 : !linked[1] ? 1 : 2;  // the edge (t[j], t[j+1]) that would become boundary
    const VertexIndex a = t[j], c = t[(j + 1) % 3];
    return !fan_contains(faces, neighbor, neighbor[face][(j + 2) % 3], a, c, in_region);
  }
  return false;  // k == 0: not adjacent; k == 3: would close a hole
}

//! False when `face` is linked to a region face across an edge whose dihedral angle exceeds the hard angle
//! (given as its cosine): adding it would make that edge interior, and hard edges must stay seams.
template <class InRegion>
bool soft_links(const Topology& topology, FaceIndex face, double cos_hard, InRegion in_region) {
  for (FaceIndex g : topology.neighbor[face])
    if (g != kNone && in_region(g) && topology.normals[face].dot(topology.normals[g]) < cos_hard)
      return false;
  return true;
}

}  // namespace unfold::disc_rule
