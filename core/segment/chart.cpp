// make_chart and is_disc: a chart as plain data, and the independent check that it is a disc.
#include <algorithm>
#include <tuple>

#include "common/index_map.h"
#include "segment/patch.h"
#include "segment/segment.h"
#include "segment/wedges.h"

namespace unfold {
namespace {

// Every local face reachable from face 0 through links inside the patch.
bool connected(const Patch& patch) {
  std::vector<std::uint8_t> seen(patch.faces.size(), 0);
  std::vector<FaceIndex> stack = {0};
  seen[0] = 1;
  std::size_t reached = 1;
  while (!stack.empty()) {
    const FaceIndex f = stack.back();
    stack.pop_back();
    for (FaceIndex g : patch.neighbor[f])
      if (g != kNone && !seen[g]) {
        seen[g] = 1;
        ++reached;
        stack.push_back(g);
      }
  }
  return reached == patch.faces.size();
}

// Counts the undirected edges; false when an edge has 3+ faces or 2 faces that are not linked to each other.
bool count_edges(const Patch& patch, std::size_t& edges) {
  std::vector<std::tuple<VertexIndex, VertexIndex, FaceIndex>> half;
  half.reserve(3 * patch.triangles.size());
  for (FaceIndex f = 0; f < patch.triangles.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = patch.triangles[f][i], b = patch.triangles[f][(i + 1) % 3];
      half.emplace_back(std::min(a, b), std::max(a, b), f);
    }
  std::sort(half.begin(), half.end());
  edges = 0;
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && std::get<0>(half[j]) == std::get<0>(half[i]) &&
           std::get<1>(half[j]) == std::get<1>(half[i]))
      ++j;
    if (j - i > 2) return false;
    if (j - i == 2) {
      const auto& links = patch.neighbor[std::get<2>(half[i])];
      if (std::find(links.begin(), links.end(), std::get<2>(half[i + 1])) == links.end()) return false;
    }
    ++edges;
    i = j;
  }
  return true;
}

// True when, for every vertex, walking its fan through links reaches all faces that contain it.
bool single_fans(const Patch& patch) {
  const std::size_t nv = patch.vertices.size();
  std::vector<std::uint32_t> incident(nv, 0);
  std::vector<FaceIndex> some_face(nv, kNone);
  for (FaceIndex f = 0; f < patch.triangles.size(); ++f)
    for (VertexIndex v : patch.triangles[f]) {
      ++incident[v];
      some_face[v] = f;
    }
  for (VertexIndex v = 0; v < nv; ++v) {
    std::uint32_t reached = 1;
    bool closed = false;
    for (int direction = 0; direction < 2 && !closed; ++direction) {
      FaceIndex face = some_face[v];
      while (reached <= incident[v]) {
        const Triangle& t = patch.triangles[face];
        const int i = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        const FaceIndex next = patch.neighbor[face][direction == 0 ? i : (i + 2) % 3];
        if (next == kNone) break;
        if (next == some_face[v]) {
          closed = true;
          break;
        }
        ++reached;
        face = next;
      }
    }
    if (reached != incident[v]) return false;
  }
  return true;
}

}  // namespace

Chart make_chart(const Topology& topology, std::span<const FaceIndex> faces) {
  Chart chart;
  IndexMap local(faces.size());
  chart.triangles.reserve(faces.size());
  chart.to_mesh_face.reserve(faces.size());
  for (FaceIndex f : faces) {
    if (f >= topology.faces.size()) continue;  // precondition violated: skip rather than read out of range
    Triangle t;
    for (int c = 0; c < 3; ++c) {
      const VertexIndex v = topology.faces[f][c];
      const auto [index, added] = local.emplace(v, VertexIndex(chart.positions.size()));
      if (added) {
        chart.positions.push_back(topology.positions[v]);
        chart.to_mesh_vertex.push_back(v);
      }
      t[c] = index;
    }
    chart.triangles.push_back(t);
    chart.to_mesh_face.push_back(f);
  }
  return chart;
}

Chart make_chart(const Topology& topology, std::span<const FaceIndex> faces, std::span<const std::uint32_t> cut) {
  auto patch = make_patch(topology, faces);
  if (!patch) return {};  // precondition violated
  std::uint32_t wedges = 0;
  const std::vector<std::uint32_t> wedge = wedge_of_corner(
      *patch,
      [&](FaceIndex f, int i) { return std::binary_search(cut.begin(), cut.end(), 3 * patch->faces[f] + i); },
      wedges);
  Chart chart;
  chart.positions.resize(wedges);
  chart.to_mesh_vertex.resize(wedges);
  chart.triangles.resize(patch->triangles.size());
  chart.to_mesh_face = patch->faces;
  for (FaceIndex f = 0; f < patch->triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t w = wedge[3 * f + k];
      const VertexIndex v = topology.faces[patch->faces[f]][k];
      chart.triangles[f][k] = w;
      chart.positions[w] = topology.positions[v];
      chart.to_mesh_vertex[w] = v;
    }
  return chart;
}

bool is_disc(const Topology& topology, std::span<const FaceIndex> faces) {
  if (faces.empty()) return false;
  auto patch = make_patch(topology, faces);
  if (!patch) return false;
  std::size_t edges = 0;
  if (!connected(*patch) || !count_edges(*patch, edges) || !single_fans(*patch)) return false;
  return std::int64_t(patch->vertices.size()) - std::int64_t(edges) + std::int64_t(faces.size()) == 1;
}

}  // namespace unfold
