#include "segment/patch.h"

#include <string>
#include <unordered_map>

namespace unfold {

Result<Patch> make_patch(const Topology& topology, std::span<const FaceIndex> faces) {
  Patch patch;
  patch.faces.assign(faces.begin(), faces.end());
  std::unordered_map<FaceIndex, FaceIndex> local_face;
  local_face.reserve(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const FaceIndex f = faces[i];
    if (f >= topology.faces.size())
      return fail(Errc::invalid_argument, "face " + std::to_string(f) + " out of range");
    if (topology.degenerate[f])
      return fail(Errc::invalid_argument, "face " + std::to_string(f) + " is degenerate");
    if (!local_face.emplace(f, FaceIndex(i)).second)
      return fail(Errc::invalid_argument, "face " + std::to_string(f) + " listed twice");
  }
  std::unordered_map<VertexIndex, VertexIndex> local_vertex;
  local_vertex.reserve(faces.size());
  patch.triangles.resize(faces.size());
  patch.neighbor.resize(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const VertexIndex v = topology.faces[faces[i]][c];
      auto [it, added] = local_vertex.emplace(v, VertexIndex(patch.vertices.size()));
      if (added) patch.vertices.push_back(v);
      patch.triangles[i][c] = it->second;
      const FaceIndex g = topology.neighbor[faces[i]][c];
      auto found = g == kNone ? local_face.end() : local_face.find(g);
      patch.neighbor[i][c] = found == local_face.end() ? kNone : found->second;
    }
  }
  return patch;
}

}  // namespace unfold
