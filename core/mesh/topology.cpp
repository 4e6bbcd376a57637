#include "mesh/topology.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <utility>

namespace unfold {
namespace {

constexpr double kDegenerateAreaRatio = 1e-12;  // same spirit as uvjudge's zeroArea3D
constexpr std::size_t kCheckEvery = 1u << 16;   // polling interval of run.check() in long loops

// Bits of a coordinate with -0.0 folded onto +0.0, so that equal values weld.
std::uint64_t coordinate_bits(double x) { return std::bit_cast<std::uint64_t>(x == 0.0 ? 0.0 : x); }

std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

std::uint64_t position_hash(const Eigen::Vector3d& p) {
  std::uint64_t h = mix(coordinate_bits(p.x()));
  h = mix(h ^ coordinate_bits(p.y()));
  return mix(h ^ coordinate_bits(p.z()));
}

bool same_position(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return coordinate_bits(a.x()) == coordinate_bits(b.x()) &&
         coordinate_bits(a.y()) == coordinate_bits(b.y()) && coordinate_bits(a.z()) == coordinate_bits(b.z());
}

Status check_input(const TriangleMesh& mesh) {
  const std::size_t n = mesh.positions.size();
  if (n >= kNone || mesh.triangles.size() >= kNone / 3)
    return fail(Errc::too_large, "the mesh has too many vertices or triangles for 32-bit indices");
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (VertexIndex v : mesh.triangles[f]) {
      if (v >= n)
        return fail(Errc::invalid_argument, "triangle " + std::to_string(f) + " indexes vertex " +
                                                std::to_string(v) + " of " + std::to_string(n));
      if (!mesh.positions[v].allFinite())
        return fail(Errc::invalid_argument, "vertex " + std::to_string(v) + " has a non-finite position");
    }
  return {};
}

// Welds bit-identical positions with an open-addressing table; welded ids follow first appearance, so the
// result does not depend on the hash.
Status weld_vertices(const TriangleMesh& mesh, Topology& topo, RunContext& run) {
  const std::size_t n = mesh.positions.size();
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  std::vector<VertexIndex> table(capacity, kNone);
  topo.weld.resize(n);
  topo.positions.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const Eigen::Vector3d& p = mesh.positions[i];
    std::size_t slot = position_hash(p) & (capacity - 1);
    while (table[slot] != kNone && !same_position(topo.positions[table[slot]], p))
      slot = (slot + 1) & (capacity - 1);
    if (table[slot] == kNone) {
      table[slot] = VertexIndex(topo.positions.size());
      topo.positions.push_back(p);
    }
    topo.weld[i] = table[slot];
  }
  topo.repairs.welded_vertices = n - topo.positions.size();
  return {};
}

// Welded faces, normals, areas and the degenerate flags.
void build_faces(const TriangleMesh& mesh, Topology& topo) {
  const std::size_t m = mesh.triangles.size();
  topo.faces.resize(m);
  topo.normals.assign(m, Eigen::Vector3d::Zero());
  topo.areas.assign(m, 0.0);
  topo.degenerate.assign(m, 0);
  // The normals hold each face's cross product until the total area, which the degenerate test needs, is
  // known (a separate array was 33 MB of fresh pages on 1.4M triangles).
  std::vector<Eigen::Vector3d>& cross = topo.normals;
  double total_area = 0.0;
  for (std::size_t f = 0; f < m; ++f) {
    const Triangle& t = mesh.triangles[f];
    Triangle w = {topo.weld[t[0]], topo.weld[t[1]], topo.weld[t[2]]};
    topo.faces[f] = w;
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) {
      topo.degenerate[f] = 1;
      continue;
    }
    const Eigen::Vector3d& p0 = topo.positions[w[0]];
    cross[f] = (topo.positions[w[1]] - p0).cross(topo.positions[w[2]] - p0);
    total_area += 0.5 * cross[f].norm();
  }
  const double threshold = kDegenerateAreaRatio * total_area;
  for (std::size_t f = 0; f < m; ++f) {
    if (topo.degenerate[f]) continue;
    const double length = cross[f].norm();
    const double area = 0.5 * length;
    if (!(area > threshold) || !(length > 0.0)) {
      topo.degenerate[f] = 1;
      topo.normals[f] = Eigen::Vector3d::Zero();
      continue;
    }
    topo.areas[f] = area;
    topo.normals[f] = cross[f] / length;
  }
  topo.repairs.degenerate_faces = std::count(topo.degenerate.begin(), topo.degenerate.end(), std::uint8_t{1});
}

// One half-edge of a non-degenerate face, filed under its smaller vertex.
struct HalfEdge {
  VertexIndex hi;    // the larger vertex of the edge
  std::uint32_t id;  // face * 3 + corner
};

// Links faces across edges used by exactly two faces in opposite directions. Half-edges are bucketed by their
// smaller vertex (counting sort), so grouping is linear in the face count.
Status link_faces(Topology& topo, RunContext& run) {
  const std::size_t m = topo.faces.size();
  const std::size_t nv = topo.positions.size();
  topo.neighbor.assign(m, {kNone, kNone, kNone});
  std::vector<std::uint32_t> start(nv + 1, 0);
  for (std::size_t f = 0; f < m; ++f) {
    if (topo.degenerate[f]) continue;
    const Triangle& t = topo.faces[f];
    for (int i = 0; i < 3; ++i) ++start[std::min(t[i], t[(i + 1) % 3]) + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<HalfEdge> edges(start[nv]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < m; ++f) {
    if (topo.degenerate[f]) continue;
    const Triangle& t = topo.faces[f];
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = t[i], b = t[(i + 1) % 3];
      edges[fill[std::min(a, b)]++] = {std::max(a, b), std::uint32_t(f * 3 + i)};
    }
  }
  fill = {};
  auto forward =
      [&](std::uint32_t id) {  // true when the half-edge runs from the smaller to the larger vertex
        const Triangle& t = topo.faces[id / 3];
        return t[id % 3] < t[(id % 3 + 1) % 3];
      };
  for (std::size_t v = 0; v < nv; ++v) {
    if (v % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    auto first = edges.begin() + start[v], last = edges.begin() + start[v + 1];
    std::sort(first, last,
              [](const HalfEdge& x, const HalfEdge& y) { return x.hi != y.hi ? x.hi < y.hi : x.id < y.id; });
    for (auto group = first; group != last;) {
      auto end = group;
      while (end != last && end->hi == group->hi) ++end;
      const auto count = end - group;
      if (count == 2) {
        const std::uint32_t x = group[0].id, y = group[1].id;
        if (forward(x) != forward(y)) {
          topo.neighbor[x / 3][x % 3] = y / 3;
          topo.neighbor[y / 3][y % 3] = x / 3;
        } else {
          ++topo.repairs.inconsistent_edges;
        }
      } else if (count > 2) {
        ++topo.repairs.nonmanifold_edges;
      }
      group = end;
    }
  }
  return {};
}

}  // namespace

Result<Topology> build_topology(const TriangleMesh& mesh, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(check_input(mesh));
  Topology topo;
  UNFOLD_RETURN_IF_ERROR(weld_vertices(mesh, topo, run));
  run.progress("topology", 0.3);
  build_faces(mesh, topo);
  UNFOLD_RETURN_IF_ERROR(run.check());
  run.progress("topology", 0.5);
  UNFOLD_RETURN_IF_ERROR(link_faces(topo, run));
  run.progress("topology", 1.0);
  return topo;
}

}  // namespace unfold
