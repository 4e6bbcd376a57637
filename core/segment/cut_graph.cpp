// cut_to_disc: cones by farthest-point sampling, a Steiner tree of shortest paths through them, then the
// complement of a spanning tree of faces, pruned of dangling edges.
#include "segment/cut_graph.h"

#include <algorithm>
#include <limits>
#include <queue>

#include "segment/patch.h"
#include "segment/wedges.h"

namespace unfold {
namespace {

// The component as a graph of wedge vertices and undirected edges; interior edges are named by their
// smaller half-edge 3 * f + i (local faces), boundary edges are listed apart.
struct EdgeGraph {
  std::uint32_t vertices = 0;
  std::vector<std::uint32_t> wedge;                   // per local corner
  std::vector<std::uint32_t> interior;                // representative half-edges, ascending
  std::vector<std::uint32_t> boundary;                // boundary half-edges
  std::vector<std::uint32_t> twin;                    // per half-edge, its twin or kNone
  std::vector<std::vector<std::uint32_t>> incident;   // per wedge, representative interior half-edges
};

std::uint32_t tail(const EdgeGraph& g, std::uint32_t h) { return g.wedge[h]; }
std::uint32_t head(const EdgeGraph& g, std::uint32_t h) { return g.wedge[3 * (h / 3) + (h % 3 + 1) % 3]; }

EdgeGraph build_graph(const Patch& patch) {
  EdgeGraph g;
  g.wedge = wedge_of_corner(patch, [](FaceIndex, int) { return false; }, g.vertices);
  g.twin.assign(3 * patch.triangles.size(), kNone);
  for (FaceIndex f = 0; f < patch.triangles.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t h = 3 * f + i;
      const FaceIndex n = patch.neighbor[f][i];
      const int j = n == kNone ? -1
                               : twin_edge(patch, n, patch.triangles[f][i], patch.triangles[f][(i + 1) % 3]);
      if (j < 0) {
        g.boundary.push_back(h);
        continue;
      }
      g.twin[h] = 3 * n + j;
      if (h < g.twin[h]) g.interior.push_back(h);
    }
  g.incident.resize(g.vertices);
  for (std::uint32_t h : g.interior) {
    g.incident[tail(g, h)].push_back(h);
    g.incident[head(g, h)].push_back(h);
  }
  return g;
}

double edge_length(const Topology& topology, const Patch& patch, std::uint32_t h) {
  const Triangle& t = topology.faces[patch.faces[h / 3]];
  return (topology.positions[t[h % 3]] - topology.positions[t[(h % 3 + 1) % 3]]).norm();
}

// Shortest-path distances over interior edges from every source at distance 0; `via` gets the edge each
// vertex was reached by (kNone at sources and unreached vertices).
std::vector<double> dijkstra(const Topology& topology, const Patch& patch, const EdgeGraph& g,
                             const std::vector<std::uint32_t>& sources, std::vector<std::uint32_t>& via) {
  std::vector<double> dist(g.vertices, std::numeric_limits<double>::infinity());
  via.assign(g.vertices, kNone);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::uint32_t s : sources) {
    dist[s] = 0;
    queue.push({0.0, s});
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (std::uint32_t h : g.incident[v]) {
      const std::uint32_t w = tail(g, h) == v ? head(g, h) : tail(g, h);
      const double nd = d + edge_length(topology, patch, h);
      if (nd < dist[w]) {
        dist[w] = nd;
        via[w] = h;
        queue.push({nd, w});
      }
    }
  }
  return dist;
}

// Farthest-point samples: the first is the vertex farthest from wedge 0, each next one the farthest from all
// chosen so far (ties to the lower index).
std::vector<std::uint32_t> pick_cones(const Topology& topology, const Patch& patch, const EdgeGraph& g, int count) {
  std::vector<std::uint32_t> via;
  std::vector<double> dist = dijkstra(topology, patch, g, {0}, via);
  std::vector<std::uint32_t> cones;
  while (cones.size() < std::size_t(count) && cones.size() < g.vertices) {
    const auto far = std::max_element(dist.begin(), dist.end());
    if (*far <= 0.0 && !cones.empty()) break;
    cones.push_back(std::uint32_t(far - dist.begin()));
    const std::vector<double> from_new = dijkstra(topology, patch, g, {cones.back()}, via);
    for (std::uint32_t v = 0; v < g.vertices; ++v) dist[v] = std::min(dist[v], from_new[v]);
  }
  return cones;
}

// Marks the edges of a tree of shortest paths joining the cones in the order they were picked.
std::vector<std::uint8_t> steiner_edges(const Topology& topology, const Patch& patch, const EdgeGraph& g,
                                        const std::vector<std::uint32_t>& cones, RunContext& run, Status& status) {
  std::vector<std::uint8_t> on_path(3 * patch.triangles.size(), 0);
  if (cones.empty()) return on_path;
  std::vector<std::uint32_t> tree = {cones[0]};
  std::vector<std::uint8_t> in_tree(g.vertices, 0);
  in_tree[cones[0]] = 1;
  std::vector<std::uint32_t> via;
  for (std::size_t c = 1; c < cones.size(); ++c) {
    if (status = run.check(); !status) return on_path;
    if (in_tree[cones[c]]) continue;
    dijkstra(topology, patch, g, tree, via);
    for (std::uint32_t v = cones[c]; !in_tree[v] && via[v] != kNone;) {
      const std::uint32_t h = via[v];
      on_path[h] = 1;
      in_tree[v] = 1;
      tree.push_back(v);
      v = tail(g, h) == v ? head(g, h) : tail(g, h);
    }
  }
  return on_path;
}

// Breadth-first spanning tree of the faces that never crosses a path edge; returns which interior edges
// (by representative) it crosses.
std::vector<std::uint8_t> crossed_by_face_tree(const Patch& patch, const EdgeGraph& g,
                                               const std::vector<std::uint8_t>& on_path) {
  std::vector<std::uint8_t> crossed(3 * patch.triangles.size(), 0), seen(patch.triangles.size(), 0);
  std::queue<FaceIndex> queue;
  queue.push(0);
  seen[0] = 1;
  while (!queue.empty()) {
    const FaceIndex f = queue.front();
    queue.pop();
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t h = 3 * f + i;
      if (g.twin[h] == kNone) continue;
      const std::uint32_t rep = std::min(h, g.twin[h]);
      const FaceIndex n = g.twin[h] / 3;
      if (seen[n] || on_path[rep]) continue;
      seen[n] = 1;
      crossed[rep] = 1;
      queue.push(n);
    }
  }
  return crossed;
}

// Removes cut edges that dangle (an end, not a cone, with no other cut or boundary edge) until none does.
void prune(const EdgeGraph& g, std::vector<std::uint8_t>& cut, const std::vector<std::uint8_t>& is_cone) {
  std::vector<std::uint32_t> degree(g.vertices, 0);
  for (std::uint32_t h : g.boundary) ++degree[tail(g, h)], ++degree[head(g, h)];
  for (std::uint32_t h : g.interior)
    if (cut[h]) ++degree[tail(g, h)], ++degree[head(g, h)];
  std::vector<std::uint32_t> stack;
  for (std::uint32_t v = 0; v < g.vertices; ++v)
    if (degree[v] == 1 && !is_cone[v]) stack.push_back(v);
  while (!stack.empty()) {
    const std::uint32_t v = stack.back();
    stack.pop_back();
    if (degree[v] != 1 || is_cone[v]) continue;
    for (std::uint32_t h : g.incident[v]) {
      if (!cut[h]) continue;
      cut[h] = 0;
      const std::uint32_t w = tail(g, h) == v ? head(g, h) : tail(g, h);
      --degree[v];
      if (--degree[w] == 1 && !is_cone[w]) stack.push_back(w);
      break;
    }
  }
}

}  // namespace

Result<ComponentCut> cut_to_disc(const Topology& topology, std::span<const FaceIndex> faces, int cones,
                                 RunContext& run) {
  auto patch = make_patch(topology, faces);
  if (!patch) return std::unexpected(patch.error());
  if (patch->triangles.empty()) return ComponentCut{};
  const EdgeGraph g = build_graph(*patch);
  ComponentCut result;
  result.euler = int(std::int64_t(g.vertices) - std::int64_t(g.interior.size() + g.boundary.size()) +
                     std::int64_t(faces.size()));
  if (result.euler == 1 && !g.boundary.empty()) return result;  // a disc already
  std::vector<std::uint32_t> cone_vertices;
  if (g.boundary.empty() && result.euler == 2) cone_vertices = pick_cones(topology, *patch, g, std::max(cones, 2));
  result.cones = std::uint32_t(cone_vertices.size());
  Status status;
  const std::vector<std::uint8_t> on_path = steiner_edges(topology, *patch, g, cone_vertices, run, status);
  UNFOLD_RETURN_IF_ERROR(status);
  std::vector<std::uint8_t> cut = crossed_by_face_tree(*patch, g, on_path);
  for (std::uint32_t h : g.interior) cut[h] = !cut[h];
  std::vector<std::uint8_t> is_cone(g.vertices, 0);
  for (std::uint32_t v : cone_vertices) is_cone[v] = 1;
  prune(g, cut, is_cone);
  for (std::uint32_t h : g.interior)
    if (cut[h]) {
      result.half_edges.push_back(3 * patch->faces[h / 3] + h % 3);
      result.half_edges.push_back(3 * patch->faces[g.twin[h] / 3] + g.twin[h] % 3);
    }
  std::sort(result.half_edges.begin(), result.half_edges.end());
  return result;
}

}  // namespace unfold
