#include "segment/patch.h"

#include <string>

#include "common/index_map.h"

namespace unfold {

static_assert(IndexMap::kAbsent == kNone, "a neighbour outside the patch is kNone");

Result<Patch> make_patch(const Topology& topology, std::span<const FaceIndex> faces) {
  Patch patch;
  patch.faces.assign(faces.begin(), faces.end());
  IndexMap local_face(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const FaceIndex f = faces[i];
    if (f >= topology.faces.size())
      return fail(Errc::invalid_argument, "face " + std::to_string(f) + " out of range");
    if (topology.degenerate[f])
      return fail(Errc::invalid_argument, "face " + std::to_string(f) + " is degenerate");
    if (!local_face.emplace(f, FaceIndex(i)).second)
      return fail(Errc::invalid_argument, "face " + std::to_string(f) + " listed twice");
  }
  IndexMap local_vertex(faces.size());
  patch.triangles.resize(faces.size());
  patch.neighbor.resize(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const VertexIndex v = topology.faces[faces[i]][c];
      const auto [index, added] = local_vertex.emplace(v, VertexIndex(patch.vertices.size()));
      if (added) patch.vertices.push_back(v);
      patch.triangles[i][c] = index;
      const FaceIndex g = topology.neighbor[faces[i]][c];
      patch.neighbor[i][c] = g == kNone ? kNone : local_face.find(g);
    }
  }
  return patch;
}

}  // namespace unfold
