#include "metrics/boundary_certificate.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <vector>

#include "common/bucket_sort.h"

namespace unfold::metrics_detail {
namespace {

//! Relative allowance of the orientation sign: far above the rounding of two products, far below geometry.
constexpr double kOrientEps = 1e-12;

//! +1 or -1 when r is certainly left or right of p -> q, 0 when too close to the line to tell.
int orientation(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
  const double ax = q.x() - p.x(), ay = q.y() - p.y(), bx = r.x() - p.x(), by = r.y() - p.y();
  const double det = ax * by - ay * bx, bound = kOrientEps * (std::abs(ax * by) + std::abs(ay * bx));
  return det > bound ? 1 : det < -bound ? -1 : 0;
}

struct Segment {
  VertexIndex from = 0, to = 0;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
};

//! The boundary edges (used by one triangle), in the triangles' direction, with next[v] the boundary edge
//! leaving v. False when an edge has more than two uses or two in one direction, or a vertex two boundary
//! edges leaving it: the winding argument needs a manifold boundary.
bool boundary_edges(std::span<const Triangle> triangles, std::size_t vertices, std::vector<Segment>& out,
                    std::vector<VertexIndex>& next) {
  struct Use {
    VertexIndex from, to;
  };
  auto emit = [&](const auto& sink) {
    for (const Triangle& t : triangles)
      for (int k = 0; k < 3; ++k) sink(Use{t[k], t[(k + 1) % 3]});
  };
  // By undirected edge (lower vertex first), each edge's uses together.
  const auto lower = [](const Use& u) { return std::min(u.from, u.to); };
  const auto upper = [](const Use& u) { return std::max(u.from, u.to); };
  const std::vector<Use> uses = bucket_sorted<Use>(vertices, emit, lower, [&](const Use& a, const Use& b) {
    return std::tuple(lower(a), upper(a), a.from) < std::tuple(lower(b), upper(b), b.from);
  });
  next.assign(vertices, kNone);
  for (std::size_t i = 0; i < uses.size();) {
    int forward = 0, backward = 0;  // the uses of one undirected edge, by the direction of the first
    std::size_t j = i;
    for (; j < uses.size() && lower(uses[j]) == lower(uses[i]) && upper(uses[j]) == upper(uses[i]); ++j)
      (uses[j].from == uses[i].from ? forward : backward) += 1;
    if (forward > 1 || backward > 1) return false;
    if (forward + backward == 1) {
      if (next[uses[i].from] != kNone) return false;  // two boundary edges leave one vertex
      next[uses[i].from] = uses[i].to;
      out.push_back({uses[i].from, uses[i].to, 0, 0, 0, 0});
    }
    i = j;
  }
  return !out.empty();
}

//! A boundary loop: its vertices in order and its bounding box.
struct Loop {
  std::vector<VertexIndex> vertices;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  bool outer = false;  //!< wound the triangles' way (a chart's outline; the others are holes)
};

//! The loops of `next`; false when one has near-zero area (its orientation is not certain).
bool boundary_loops(std::span<const Eigen::Vector2d> uv, const std::vector<VertexIndex>& next, bool positive,
                    std::vector<Loop>& loops) {
  std::vector<char> seen(next.size(), 0);
  for (VertexIndex s = 0; s < next.size(); ++s) {
    if (next[s] == kNone || seen[s]) continue;
    Loop loop;
    double twice_area = 0, scale = 0;
    for (VertexIndex v = s; !seen[v]; v = next[v]) {
      if (next[v] == kNone) return false;  // an open chain: cannot happen with in = out, but be safe
      seen[v] = 1;
      loop.vertices.push_back(v);
      const Eigen::Vector2d &a = uv[v], &b = uv[next[v]];
      twice_area += a.x() * b.y() - a.y() * b.x();
      scale += std::abs(a.x() * b.y()) + std::abs(a.y() * b.x());
      loop.x0 = std::min(loop.x0, a.x()), loop.x1 = std::max(loop.x1, a.x());
      loop.y0 = std::min(loop.y0, a.y()), loop.y1 = std::max(loop.y1, a.y());
    }
    if (!(std::abs(twice_area) > kOrientEps * scale)) return false;
    loop.outer = (twice_area > 0) == positive;
    loops.push_back(std::move(loop));
  }
  return true;
}

//! Adds the winding number of `loop` around p to `winding`; false when p is too close to an edge to tell.
bool add_winding(std::span<const Eigen::Vector2d> uv, const Loop& loop, const Eigen::Vector2d& p, int& winding) {
  for (std::size_t i = 0; i < loop.vertices.size(); ++i) {
    const Eigen::Vector2d &a = uv[loop.vertices[i]], &b = uv[loop.vertices[(i + 1) % loop.vertices.size()]];
    const bool up = a.y() <= p.y() && p.y() < b.y(), down = b.y() <= p.y() && p.y() < a.y();
    if (!up && !down) continue;
    const int side = orientation(a, b, p);
    if (side == 0) return false;
    if (up && side > 0) ++winding;
    if (down && side < 0) --winding;
  }
  return true;
}

//! Past this many loops the nesting check (pairs of loops by bounding box) is left to the exact search.
constexpr std::size_t kMaxLoops = 1 << 14;

//! With simple, disjoint loops the triangles covering a point number the loops' winding around it, which is
//! largest just inside an outline. True when every outline lies where the other loops wind 0 times (outside
//! every other chart, or in a hole of one), so that no point is covered twice.
bool outlines_uncovered(std::span<const Eigen::Vector2d> uv, const std::vector<Loop>& loops) {
  if (loops.size() > kMaxLoops) return false;
  bool any = false;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    if (!loops[l].outer) continue;
    any = true;
    const Eigen::Vector2d& p = uv[loops[l].vertices.front()];
    int winding = 0;
    for (std::size_t m = 0; m < loops.size(); ++m) {
      const Loop& other = loops[m];
      if (m == l || p.x() < other.x0 || p.x() > other.x1 || p.y() < other.y0 || p.y() > other.y1) continue;
      if (!add_winding(uv, other, p, winding)) return false;
    }
    if (winding != 0) return false;
  }
  return any;
}

//! Whether two boundary segments certainly share no point (for consecutive ones: certainly do not fold back
//! onto each other at their common vertex).
bool certainly_apart(std::span<const Eigen::Vector2d> uv, const Segment& s, const Segment& t) {
  const bool s_then_t = s.to == t.from, t_then_s = t.to == s.from;
  if (s_then_t && t_then_s) return false;  // a loop of two edges
  if (s_then_t || t_then_s) {
    const VertexIndex v = s_then_t ? s.to : s.from, a = s_then_t ? s.from : s.to, b = s_then_t ? t.to : t.from;
    return orientation(uv[v], uv[a], uv[b]) != 0 || (uv[a] - uv[v]).dot(uv[b] - uv[v]) < 0;
  }
  const int d1 = orientation(uv[t.from], uv[t.to], uv[s.from]), d2 = orientation(uv[t.from], uv[t.to], uv[s.to]);
  if (d1 != 0 && d1 == d2) return true;
  const int d3 = orientation(uv[s.from], uv[s.to], uv[t.from]), d4 = orientation(uv[s.from], uv[s.to], uv[t.to]);
  return d3 != 0 && d3 == d4;
}

//! Sweeps the segments by x: every pair whose closed bounding boxes meet must be certainly apart.
bool boundary_is_simple(std::span<const Eigen::Vector2d> uv, std::vector<Segment>& segments) {
  for (Segment& s : segments) {
    const Eigen::Vector2d &a = uv[s.from], &b = uv[s.to];
    s.x0 = std::min(a.x(), b.x()), s.x1 = std::max(a.x(), b.x());
    s.y0 = std::min(a.y(), b.y()), s.y1 = std::max(a.y(), b.y());
  }
  std::sort(segments.begin(), segments.end(), [](const Segment& a, const Segment& b) {
    return a.x0 < b.x0 || (a.x0 == b.x0 && a.from < b.from);
  });
  std::vector<const Segment*> active;
  for (const Segment& s : segments) {
    std::erase_if(active, [&](const Segment* a) { return a->x1 < s.x0; });
    for (const Segment* a : active)
      if (a->y0 <= s.y1 && s.y0 <= a->y1 && !certainly_apart(uv, *a, s)) return false;
    active.push_back(&s);
  }
  return true;
}

}  // namespace

bool boundary_proves_no_overlap(std::span<const Triangle> triangles, std::span<const Eigen::Vector2d> uv,
                                bool positive) {
  std::vector<Segment> segments;
  std::vector<VertexIndex> next;
  std::vector<Loop> loops;
  return boundary_edges(triangles, uv.size(), segments, next) && boundary_loops(uv, next, positive, loops) &&
         boundary_is_simple(uv, segments) && outlines_uncovered(uv, loops);
}

bool boundary_at_one_uv_proves_no_overlap(std::span<const Triangle> triangles,
                                          std::span<const Eigen::Vector2d> uv, bool positive) {
  // Open addressing on the UV's bits, at most half full; -0.0 and 0.0 may stay apart, which only costs
  // proofs.
  std::vector<VertexIndex> slot(std::bit_ceil(std::max<std::size_t>(2 * uv.size(), 16)), kNone);
  std::vector<VertexIndex> merged(uv.size(), kNone);  // per vertex: its vertex at one UV
  std::vector<Eigen::Vector2d> at;
  const std::size_t mask = slot.size() - 1;
  auto vertex_at = [&](VertexIndex v) {
    if (merged[v] != kNone) return merged[v];
    const Eigen::Vector2d& c = uv[v];
    const std::uint64_t hash = std::bit_cast<std::uint64_t>(c.x()) * 0x9E3779B97F4A7C15ull ^
                               std::bit_cast<std::uint64_t>(c.y()) * 0xC2B2AE3D27D4EB4Full;
    std::size_t i = (hash ^ (hash >> 29)) & mask;
    while (slot[i] != kNone && at[slot[i]] != c) i = (i + 1) & mask;
    if (slot[i] == kNone) slot[i] = static_cast<VertexIndex>(at.size()), at.push_back(c);
    return merged[v] = slot[i];
  };
  std::vector<Triangle> renamed(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) renamed[t][k] = vertex_at(triangles[t][k]);
  return boundary_proves_no_overlap(renamed, at, positive);
}

}  // namespace unfold::metrics_detail
