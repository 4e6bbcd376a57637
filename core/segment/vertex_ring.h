#pragma once
//! The faces around a vertex, walked through their links (internal header of segment).

#include <cstddef>
#include <vector>

#include "mesh/topology.h"

namespace unfold {

//! Where vertex v sits in triangle t (0, 1 or 2): edge corner_of(t, v) leaves v forward.
inline int corner_of(const Triangle& t, VertexIndex v) { return t[0] == v ? 0 : t[1] == v ? 1 : 2; }

//! The faces around vertex v from face `start` (which has v), each linked to the next across the edge that
//! leaves v forward, when they close around v within max_faces. False at a boundary or cut edge, or past
//! max_faces; `ring` then holds the faces walked. A vertex where two fans touch closes one of them.
inline bool ring_around(const Topology& t, VertexIndex v, FaceIndex start, std::vector<FaceIndex>& ring,
                        std::size_t max_faces) {
  ring.clear();
  for (FaceIndex face = start; ring.size() < max_faces;) {
    ring.push_back(face);
    face = t.neighbor[face][corner_of(t.faces[face], v)];
    if (face == kNone) return false;
    if (face == start) return true;
  }
  return false;
}

}  // namespace unfold
