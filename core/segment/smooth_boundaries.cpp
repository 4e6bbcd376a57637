// smooth_boundaries: wears away the teeth and zigzags of chart boundaries, one disc-preserving move at a
// time.
#include "segment/smooth_boundaries.h"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "segment/disc_rule.h"
#include "segment/vertex_ring.h"

namespace unfold {
namespace {

constexpr int kPasses = 4;                    // passes over all faces: each wears away one layer of teeth
constexpr std::size_t kPollEvery = 1u << 14;  // faces between cancellation polls
constexpr std::size_t kMaxFan = 4;            // faces of a vertex's fan moved at once at most
constexpr std::size_t kMaxRing = 32;          // faces around a vertex looked at at most

class Smoother {
 public:
  Smoother(const Topology& t, const SegmentOptions& options, std::vector<FaceIndex>& chart_of,
           std::uint32_t count)
      : t_(t),
        cos_deviation_(std::cos(options.max_normal_deviation * std::numbers::pi / 180.0)),
        cos_hard_(std::cos(options.hard_angle * std::numbers::pi / 180.0)),
        chart_of_(chart_of),
        normal_sum_(count, Eigen::Vector3d::Zero()),
        face_at_(t.positions.size(), kNone),
        faces_at_(t.positions.size(), 0) {
    for (FaceIndex f = 0; f < t.faces.size(); ++f) {
      if (chart_of[f] != kNone) normal_sum_[chart_of[f]] += t.areas[f] * t.normals[f];
      if (t.degenerate[f]) continue;
      for (VertexIndex v : t.faces[f]) {
        if (face_at_[v] == kNone) face_at_[v] = f;
        ++faces_at_[v];
      }
    }
  }

  Status run(RunContext& run) {
    for (int pass = 0; pass < kPasses; ++pass) {
      std::size_t moved = 0;
      for (FaceIndex f = 0; f < t_.faces.size(); ++f) {
        if (f % kPollEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
        moved += try_move(f);
      }
      mark_boundary_vertices();
      for (VertexIndex v = 0; v < t_.positions.size(); ++v) {
        if (v % kPollEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
        if (on_boundary_[v]) moved += try_fan_move(v);
      }
      if (moved == 0) break;
    }
    return {};
  }

 private:
  // Where v sits in face f (0, 1 or 2): edge corner(f, v) leaves v forward, the opposite edge is the next.
  int corner(FaceIndex f, VertexIndex v) const { return corner_of(t_.faces[f], v); }

  // The faces around vertex v in order (each linked to the next across the edge that leaves v forward), when
  // they close around it and are all of v's faces: v is inside the surface, with one fan (a vertex where
  // two fans touch is not). False otherwise, or when more than kMaxRing.
  bool ring_of(VertexIndex v, FaceIndex start, std::vector<FaceIndex>& ring) const {
    return ring_around(t_, v, start, ring, kMaxRing) && ring.size() == faces_at_[v];
  }

  // Marks the vertices of edges between two charts: only there can a fan move.
  void mark_boundary_vertices() {
    on_boundary_.assign(t_.positions.size(), 0);
    for (FaceIndex f = 0; f < t_.faces.size(); ++f)
      for (int i = 0; i < 3; ++i) {
        const FaceIndex g = t_.neighbor[f][i];
        if (g != kNone && chart_of_[g] != chart_of_[f])
          on_boundary_[t_.faces[f][i]] = on_boundary_[t_.faces[f][(i + 1) % 3]] = 1;
      }
  }

  double length(VertexIndex a, VertexIndex b) const { return (t_.positions[a] - t_.positions[b]).norm(); }

  // How much shorter the boundary gets when the run ring[first..first+count) (cyclic) of chart `from` at
  // vertex v moves to chart `to`, the chart of the rest of the ring; 0 when the move is not allowed.
  // Allowed when every face across the run's outer edges is in `from` and every vertex between two run
  // faces lies inside `from` (so `from` loses v and keeps one boundary loop, and `to` gains only new
  // vertices and closes its fan at v: both stay discs), the two boundary spokes are not hard edges (they
  // become interior), and every run face is within the normal deviation of `to`.
  double fan_gain(VertexIndex v, const std::vector<FaceIndex>& ring, std::size_t first, std::size_t count,
                  FaceIndex from, FaceIndex to) {
    if (count > kMaxFan) return 0.0;
    const Eigen::Vector3d normal = normal_sum_[to].normalized();
    double outer = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      const FaceIndex f = ring[(first + k) % ring.size()];
      const int i = corner(f, v);
      const FaceIndex across = t_.neighbor[f][(i + 1) % 3];
      if (across == kNone || chart_of_[across] != from) return 0.0;
      if (t_.normals[f].dot(normal) < cos_deviation_) return 0.0;
      outer += length(t_.faces[f][(i + 1) % 3], t_.faces[f][(i + 2) % 3]);
      if (k + 1 < count && !inside(t_.faces[f][(i + 1) % 3], f, from)) return 0.0;
    }
    const FaceIndex head = ring[first], tail = ring[(first + count - 1) % ring.size()];
    const FaceIndex before = ring[(first + ring.size() - 1) % ring.size()];
    const FaceIndex after = ring[(first + count) % ring.size()];
    if (t_.normals[head].dot(t_.normals[before]) < cos_hard_ ||
        t_.normals[tail].dot(t_.normals[after]) < cos_hard_)
      return 0.0;
    const double spokes = length(v, t_.faces[head][(corner(head, v) + 2) % 3]) +
                          length(v, t_.faces[tail][(corner(tail, v) + 1) % 3]);
    return spokes - outer > 1e-9 * spokes ? spokes - outer : 0.0;
  }

  // Every face around u (starting from f) is in `chart`, and they close around u.
  bool inside(VertexIndex u, FaceIndex f, FaceIndex chart) {
    if (!ring_of(u, f, scratch_)) return false;
    for (FaceIndex g : scratch_)
      if (chart_of_[g] != chart) return false;
    return true;
  }

  // Where exactly two charts meet at an inner vertex v, each in one run of its ring, moves the run whose
  // move shortens their boundary more (a fan of up to kMaxFan faces) to the other chart. The one-face case
  // is try_move's tooth; wider fans straighten boundaries that zigzag across a vertex.
  bool try_fan_move(VertexIndex v) {
    if (face_at_[v] == kNone || !ring_of(v, face_at_[v], ring_)) return false;
    const std::size_t n = ring_.size();
    std::size_t changes = 0, start = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const FaceIndex c = chart_of_[ring_[k]];
      if (c == kNone) return false;
      if (c != chart_of_[ring_[(k + n - 1) % n]]) ++changes, start = k;
    }
    if (changes != 2) return false;
    std::size_t second = (start + 1) % n;
    while (chart_of_[ring_[second]] == chart_of_[ring_[start]]) second = (second + 1) % n;
    const std::size_t first_count = (second + n - start) % n, second_count = n - first_count;
    const FaceIndex a = chart_of_[ring_[start]], b = chart_of_[ring_[second]];
    const double gain_a = fan_gain(v, ring_, start, first_count, a, b);
    const double gain_b = fan_gain(v, ring_, second, second_count, b, a);
    if (gain_a <= 0.0 && gain_b <= 0.0) return false;
    const bool move_a = gain_a >= gain_b;
    const std::size_t first = move_a ? start : second, count = move_a ? first_count : second_count;
    const FaceIndex from = move_a ? a : b, to = move_a ? b : a;
    for (std::size_t k = 0; k < count; ++k) {
      const FaceIndex f = ring_[(first + k) % n];
      normal_sum_[from] -= t_.areas[f] * t_.normals[f];
      normal_sum_[to] += t_.areas[f] * t_.normals[f];
      chart_of_[f] = to;
      for (VertexIndex u : t_.faces[f]) on_boundary_[u] = 1;  // later vertices of this pass may move now
    }
    return true;
  }

  // The chart holding two of f's linked neighbours when its own chart holds at most one, else kNone.
  FaceIndex pull(FaceIndex f) const {
    const FaceIndex own = chart_of_[f];
    FaceIndex c[3];
    int in_own = 0;
    for (int i = 0; i < 3; ++i) {
      const FaceIndex g = t_.neighbor[f][i];
      c[i] = g == kNone ? kNone : chart_of_[g];
      in_own += c[i] == own;
    }
    if (in_own > 1) return kNone;
    for (int i = 0; i < 3; ++i)
      if (c[i] != kNone && c[i] != own && (c[i] == c[(i + 1) % 3] || c[i] == c[(i + 2) % 3])) return c[i];
    return kNone;
  }

  // Moving f out of its chart keeps that chart a disc: f hangs on it by at most one edge, and f's third
  // vertex is in no other face of it (a disc's vertex has one fan, and f's edges at that vertex lead out).
  bool try_move(FaceIndex f) {
    const FaceIndex from = chart_of_[f];
    if (from == kNone) return false;
    const FaceIndex to = pull(f);
    if (to == kNone) return false;
    auto in_to = [&](FaceIndex g) { return chart_of_[g] == to; };
    if (t_.normals[f].dot(normal_sum_[to].normalized()) < cos_deviation_) return false;
    if (!disc_rule::soft_links(t_, f, cos_hard_, in_to)) return false;
    // Exactly two linked edges with `to` (three would close a hole): keeps_disc needs no vertex test then.
    if (!disc_rule::keeps_disc(std::span<const Triangle>(t_.faces),
                               std::span<const disc_rule::Links>(t_.neighbor), f, in_to,
                               [](VertexIndex) { return true; }))
      return false;
    normal_sum_[from] -= t_.areas[f] * t_.normals[f];
    normal_sum_[to] += t_.areas[f] * t_.normals[f];
    chart_of_[f] = to;
    return true;
  }

  const Topology& t_;
  double cos_deviation_, cos_hard_;
  std::vector<FaceIndex>& chart_of_;
  std::vector<Eigen::Vector3d> normal_sum_;  // area-weighted normal per chart
  std::vector<FaceIndex> face_at_;           // per vertex: a non-degenerate face at it, or kNone
  std::vector<std::uint32_t> faces_at_;      // per vertex: its non-degenerate faces
  std::vector<FaceIndex> ring_, scratch_;    // rings walked around a vertex (reused)
  std::vector<std::uint8_t> on_boundary_;    // per vertex: on an edge between two charts (this pass)
};

}  // namespace

Status smooth_boundaries(const Topology& topology, const SegmentOptions& options,
                         std::vector<FaceIndex>& chart_of, std::uint32_t chart_count, RunContext& run) {
  return Smoother(topology, options, chart_of, chart_count).run(run);
}

}  // namespace unfold
