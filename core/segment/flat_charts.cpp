#include "segment/flat_charts.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <set>
#include <span>
#include <utility>

#include "common/bucket_sort.h"
#include "segment/segment.h"
#include "segment/vertex_ring.h"

namespace unfold {
namespace {

//! Joins stop where the joined chart's perimeter^2 / area would pass both this and each part's (a disc has
//! 4 pi, a square 16, a 2:1 rectangle 18): a long strip packs worse than the pieces it was made of. On the
//! CAD stand-ins, 16 / 18 / 20 / no bound: spur gear 46 / 33 / 28 / 13 charts at packing 0.748 / 0.741 /
//! 0.730 / 0.677 (0.773 unjoined), hex nut 11 / 11 / 7 / 4 at 0.656 / 0.656 / 0.618 / 0.451 (0.656).
constexpr double kCompact = 18.0;

constexpr double kCurved = std::numeric_limits<double>::infinity();

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t c) {
  while (parent[c] != c) c = parent[c] = parent[parent[c]];
  return c;
}

//! Faces whose normals' cosine exceeds this (1.4e-6 rad apart) lie in one plane: float positions put about
//! 1e-7 of noise in the angle sums of planar fans, which these fans are spared.
constexpr double kPlanarDot = 1.0 - 1e-12;

// The faces around a vertex (ring_around from one of them), and the curvature there.
struct Fan {
  std::vector<FaceIndex> faces;
  bool closed = false;     // the ring closed: the vertex is on no boundary or cut edge
  double curvature = 0.0;  // |2 pi - the angles' sum| when closed (0 for a fan in one plane)
};

double angle_at(const Topology& t, FaceIndex f, int i) {
  const Triangle& tri = t.faces[f];
  const Eigen::Vector3d a = t.positions[tri[(i + 1) % 3]] - t.positions[tri[i]];
  const Eigen::Vector3d b = t.positions[tri[(i + 2) % 3]] - t.positions[tri[i]];
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The fan of vertex v from face `start` (which has v), and its curvature when it closes.
void walk_fan(const Topology& t, FaceIndex start, VertexIndex v, Fan& fan) {
  fan.closed = ring_around(t, v, start, fan.faces, t.faces.size());
  fan.curvature = 0.0;
  if (!fan.closed) return;
  // A fan in one plane is flat: most of a CAD part's vertices, told without the angles.
  const Eigen::Vector3d& n = t.normals[start];
  if (std::all_of(fan.faces.begin(), fan.faces.end(),
                  [&](FaceIndex f) { return t.normals[f].dot(n) > kPlanarDot; }))
    return;
  double sum = 0.0;
  for (FaceIndex f : fan.faces) sum += angle_at(t, f, corner_of(t.faces[f], v));
  fan.curvature = std::abs(2.0 * std::numbers::pi - sum);
}

// Per chart id: the curvature of the vertices inside it (every face around them in the chart), or infinity
// once that passes max_curvature. Vertices are visited in face order and a chart is dropped at its first
// excess, so a curved scan costs a few fans per chart.
std::vector<double> chart_curvature(const Topology& t, const std::vector<FaceIndex>& chart_of,
                                    std::uint32_t count, double max_curvature) {
  std::vector<double> curvature(count, 0.0);
  std::vector<bool> visited(t.positions.size(), false);  // vertices are inside at most one chart
  Fan fan;
  for (FaceIndex f = 0; f < t.faces.size(); ++f) {
    const FaceIndex c = chart_of[f];
    if (c == kNone || std::isinf(curvature[c])) continue;
    for (VertexIndex v : t.faces[f]) {
      if (visited[v]) continue;
      visited[v] = true;
      walk_fan(t, f, v, fan);
      if (!fan.closed ||
          !std::all_of(fan.faces.begin(), fan.faces.end(), [&](FaceIndex g) { return chart_of[g] == c; }))
        continue;
      curvature[c] += fan.curvature;
      if (curvature[c] > max_curvature) {
        curvature[c] = kCurved;
        break;
      }
    }
  }
  return curvature;
}

// Whether some edge links two flat charts (curvature as chart_curvature).
bool any_flat_pair(const Topology& t, const std::vector<FaceIndex>& chart_of,
                   const std::vector<double>& curvature) {
  const auto flat = [&](FaceIndex f) { return chart_of[f] != kNone && !std::isinf(curvature[chart_of[f]]); };
  for (FaceIndex f = 0; f < t.faces.size(); ++f) {
    if (!flat(f)) continue;
    for (FaceIndex g : t.neighbor[f])
      if (g != kNone && flat(g) && chart_of[g] != chart_of[f]) return true;
  }
  return false;
}

class FlatJoiner {
 public:
  //! `curvature` per chart id as chart_curvature. Flat charts that are not discs (coplanar joins with holes)
  //! take no part.
  FlatJoiner(const Topology& t, const std::vector<FaceIndex>& chart_of, std::uint32_t count,
             double max_curvature, double hard_angle, std::vector<double> curvature)
      : t_(t),
        chart_of_(chart_of),
        max_curvature_(max_curvature),
        cos_hard_(std::cos(hard_angle * std::numbers::pi / 180.0)),
        parent_(count),
        faces_(count),
        members_(count),
        curvature_(std::move(curvature)),
        area_(count, 0.0),
        perimeter_(count, 0.0),
        seen_(t.positions.size(), 0),
        touching_(t.positions.size(), 0) {
    std::iota(parent_.begin(), parent_.end(), 0u);
    for (FaceIndex f = 0; f < t.faces.size(); ++f)
      if (chart_of[f] != kNone && !std::isinf(curvature_[chart_of[f]])) faces_[chart_of[f]].push_back(f);
    for (std::uint32_t c = 0; c < count; ++c)
      if (!faces_[c].empty() && euler_characteristic(c) == 1 && is_disc(t, faces_[c])) members_[c] = {c};
    // Per vertex, the corners 3 f + i of flat charts' faces at it.
    around_ = group_indices(3 * t.faces.size(), t.positions.size(), [&](std::size_t c) {
      return in_flat_chart(FaceIndex(c / 3)) ? std::size_t{t.faces[c / 3][c % 3]} : kSkipIndex;
    });
    for (FaceIndex f = 0; f < t.faces.size(); ++f) {
      if (!in_flat_chart(f)) continue;
      const FaceIndex c = chart_of[f];
      area_[c] += t.areas[f];
      for (int i = 0; i < 3; ++i) {
        const FaceIndex g = t.neighbor[f][i];
        if (g == kNone || chart_of[g] != c) perimeter_[c] += edge_length(f, i);
      }
    }
  }

  // V - E + F of a flat chart, counted in one pass: a plate with holes is told from a disc before is_disc
  // sorts its edges (the perforated plate subdivided to 572k triangles: 218 -> 38 ms).
  std::int64_t euler_characteristic(std::uint32_t c) {
    ++stamp_;
    std::int64_t vertices = 0, twice_edges = 0;
    for (FaceIndex f : faces_[c])
      for (int i = 0; i < 3; ++i) {
        const VertexIndex v = t_.faces[f][i];
        if (seen_[v] != stamp_) seen_[v] = stamp_, ++vertices;
        const FaceIndex g = t_.neighbor[f][i];
        twice_edges += g != kNone && chart_of_[g] == c ? 1 : 2;
      }
    return vertices - twice_edges / 2 + std::int64_t(faces_[c].size());
  }

  // Tries every adjacent pair of flat charts once per pair of groups, in face order; returns the joins made.
  std::size_t run() {
    std::size_t joins = 0;
    std::set<std::pair<std::uint32_t, std::uint32_t>> failed;
    for (FaceIndex f = 0; f < t_.faces.size(); ++f) {
      if (chart_of_[f] == kNone) continue;
      for (FaceIndex g : t_.neighbor[f]) {
        if (g == kNone || chart_of_[g] == kNone) continue;
        std::uint32_t a = find(parent_, chart_of_[f]), b = find(parent_, chart_of_[g]);
        if (a == b || members_[a].empty() || members_[b].empty()) continue;
        if (b < a) std::swap(a, b);
        if (failed.contains({a, b})) continue;
        if (t_.normals[f].dot(t_.normals[g]) >= cos_hard_ && try_join(a, b))
          ++joins;
        else
          failed.insert({a, b});
      }
    }
    return joins;
  }

  std::uint32_t root(std::uint32_t c) { return find(parent_, c); }

 private:
  // Joins groups a < b when no hard edge lies between them, they meet along one simple path and no edge
  // twice (two discs glued so are a disc), the joined chart is compact enough and the vertices the join makes
  // inner keep the total curvature within bounds. Every vertex of both groups is on a face of the smaller
  // one.
  bool try_join(std::uint32_t a, std::uint32_t b) {
    const bool a_smaller = group_faces(a) <= group_faces(b);
    const std::uint32_t small = a_smaller ? a : b, other = a_smaller ? b : a;
    ++stamp_;
    double added = 0.0, shared_length = 0.0;
    shared_.clear();
    std::size_t shared_vertices = 0;
    for (std::uint32_t c : members_[small])
      for (FaceIndex f : faces_[c])
        for (int i = 0; i < 3; ++i) {
          const FaceIndex g = t_.neighbor[f][i];
          const VertexIndex v = t_.faces[f][i], w = t_.faces[f][(i + 1) % 3];
          if (g != kNone && in_flat_chart(g) && find(parent_, chart_of_[g]) == other) {
            if (t_.normals[f].dot(t_.normals[g]) < cos_hard_) return false;
            shared_.push_back({v, w});
            shared_.push_back({w, v});
            shared_length += edge_length(f, i);
          }
          if (seen_[v] == stamp_) continue;
          seen_[v] = stamp_;
          const auto [touches, curvature] = join_at_vertex(f, v, small, other);
          shared_vertices += touches;
          if (touches) touching_[v] = stamp_;
          added += curvature;
          if (curvature_[a] + curvature_[b] + added > max_curvature_) return false;
        }
    if (!one_simple_path(shared_vertices)) return false;
    const double area = area_[a] + area_[b];
    const double perimeter = perimeter_[a] + perimeter_[b] - 2.0 * shared_length;
    const double bound = std::max({kCompact, roundness(a), roundness(b)});
    if (!(perimeter * perimeter <= bound * area) || doubles_an_edge(small, other)) return false;
    parent_[b] = a;
    curvature_[a] += curvature_[b] + added;
    area_[a] = area;
    perimeter_[a] = perimeter;
    members_[a].insert(members_[a].end(), members_[b].begin(), members_[b].end());
    members_[b].clear();
    members_[b].shrink_to_fit();
    return true;
  }

  // Whether the shared edges (shared_, both directions) form one simple path through all `vertices` that
  // touch both groups: a vertex touching both off the path would pinch the joined chart, a second path or a
  // cycle give it a hole.
  bool one_simple_path(std::size_t vertices) {
    const std::size_t edges = shared_.size() / 2;
    if (edges == 0 || vertices != edges + 1) return false;
    std::sort(shared_.begin(), shared_.end());
    const auto degree = [&](std::size_t k) {  // shared_[k] starts the run of its vertex
      std::size_t n = 1;
      while (k + n < shared_.size() && shared_[k + n][0] == shared_[k][0]) ++n;
      return n;
    };
    std::size_t start = shared_.size();
    for (std::size_t k = 0; k < shared_.size(); k += degree(k)) {
      const std::size_t d = degree(k);
      if (d > 2) return false;
      if (d == 1 && start == shared_.size()) start = k;
    }
    if (start == shared_.size()) return false;  // only cycles
    std::size_t walked = 0;
    for (VertexIndex previous = kNone, v = shared_[start][0];;) {  // along the path from one end
      const auto run = std::lower_bound(shared_.begin(), shared_.end(), std::array<VertexIndex, 2>{v, 0});
      const std::size_t k = std::size_t(run - shared_.begin());
      const std::size_t d = degree(k);
      const VertexIndex next = shared_[k][1] != previous ? shared_[k][1] : d == 2 ? shared_[k + 1][1] : kNone;
      if (next == kNone || next == previous) break;
      previous = v;
      v = next;
      if (++walked > edges) return false;
    }
    return walked == edges;
  }

  // Whether vertex v (of face f, in group `small`) touches group `other`, and its curvature when the join
  // makes it inner: every face around it in the two groups, in one closed fan.
  std::pair<bool, double> join_at_vertex(FaceIndex f, VertexIndex v, std::uint32_t small,
                                         std::uint32_t other) {
    bool touches_other = false, all_in = true;
    const std::span<const std::uint32_t> around = corners_at(v);
    for (std::uint32_t corner : around) {
      const std::uint32_t r = find(parent_, chart_of_[corner / 3]);
      touches_other |= r == other;
      all_in &= r == small || r == other;
    }
    if (!touches_other || !all_in) return {touches_other, 0.0};
    walk_fan(t_, f, v, fan_);
    const bool inner = fan_.closed && fan_.faces.size() == around.size();
    return {true, inner ? fan_.curvature : 0.0};
  }

  // Whether a face of `small` has an edge, not linked to `other`, between two vertices that a face of `other`
  // also joins (tangled input: two faces on the same three vertices): the join would have that edge twice.
  // Both ends touch both groups, so both are on the path.
  bool doubles_an_edge(std::uint32_t small, std::uint32_t other) {
    for (std::uint32_t c : members_[small])
      for (FaceIndex f : faces_[c])
        for (int i = 0; i < 3; ++i) {
          const VertexIndex v = t_.faces[f][i], w = t_.faces[f][(i + 1) % 3];
          const FaceIndex g = t_.neighbor[f][i];
          if (touching_[v] != stamp_ || touching_[w] != stamp_) continue;
          if (g != kNone && in_flat_chart(g) && find(parent_, chart_of_[g]) == other) continue;
          for (std::uint32_t corner : corners_at(v)) {
            const FaceIndex h = corner / 3;
            const Triangle& tri = t_.faces[h];
            if (find(parent_, chart_of_[h]) == other && (tri[0] == w || tri[1] == w || tri[2] == w))
              return true;
          }
        }
    return false;
  }

  double roundness(std::uint32_t group) const {
    return area_[group] > 0.0 ? perimeter_[group] * perimeter_[group] / area_[group] : 0.0;
  }

  double edge_length(FaceIndex f, int i) const {
    const Triangle& tri = t_.faces[f];
    return (t_.positions[tri[(i + 1) % 3]] - t_.positions[tri[i]]).norm();
  }

  std::span<const std::uint32_t> corners_at(VertexIndex v) const {
    return {around_.items.data() + around_.start[v], around_.items.data() + around_.start[v + 1]};
  }

  bool in_flat_chart(FaceIndex f) const {
    return chart_of_[f] != kNone && !std::isinf(curvature_[chart_of_[f]]);
  }

  std::size_t group_faces(std::uint32_t group) const {
    std::size_t n = 0;
    for (std::uint32_t c : members_[group]) n += faces_[c].size();
    return n;
  }

  const Topology& t_;
  const std::vector<FaceIndex>& chart_of_;
  double max_curvature_, cos_hard_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::vector<FaceIndex>> faces_;        // per flat chart id, its faces
  std::vector<std::vector<std::uint32_t>> members_;  // per group root, its chart ids (none: not flat)
  std::vector<double> curvature_;                    // per group root, its total curvature
  std::vector<double> area_, perimeter_;             // per group root, its 3D area and boundary length
  IndexGroups around_;                               // per vertex, the corners of flat charts' faces at it
  std::vector<std::uint32_t> seen_;                  // per vertex, the last try_join that visited it
  std::vector<std::uint32_t> touching_;              // ... and found it touching both groups
  std::uint32_t stamp_ = 0;
  Fan fan_;
  std::vector<std::array<VertexIndex, 2>> shared_;  // try_join's shared edges, both ways
};

}  // namespace

std::size_t join_flat_charts(const Topology& topology, std::vector<FaceIndex>& chart_of,
                             std::uint32_t chart_count, double max_curvature, double hard_angle) {
  std::vector<double> curvature = chart_curvature(topology, chart_of, chart_count, max_curvature);
  if (!any_flat_pair(topology, chart_of, curvature)) return 0;  // a curved scan: nothing more to do
  FlatJoiner joiner(topology, chart_of, chart_count, max_curvature, hard_angle, std::move(curvature));
  const std::size_t joins = joiner.run();
  for (FaceIndex& c : chart_of)
    if (c != kNone) c = joiner.root(c);
  return joins;
}

}  // namespace unfold
