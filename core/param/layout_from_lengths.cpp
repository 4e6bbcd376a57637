#include "param/layout_from_lengths.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace unfold {
namespace {

constexpr std::size_t kCheckEvery = 1 << 14;  //!< triangles placed between two polls of run.check()

//! A directed edge of a triangle, sorted by its (from, to) key to find the twin across an edge.
struct HalfEdge {
  std::uint64_t key;  //!< (from << 32) | to
  std::uint32_t face;
};

std::uint64_t key_of(VertexIndex from, VertexIndex to) { return (std::uint64_t{from} << 32) | to; }

//! Twice the area of a triangle with edge lengths a, b, c (Kahan's stable Heron), or 0 when degenerate.
double twice_area(double a, double b, double c) {
  if (a < b) std::swap(a, b);
  if (b < c) std::swap(b, c);
  if (a < b) std::swap(a, b);
  const double p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
  return p > 0.0 ? 0.5 * std::sqrt(p) : 0.0;
}

//! The third corner of the counter-clockwise triangle (pa, pb, x) with |pa - x| = la and |pb - x| = lb; l_ab is
//! the metric length of the base, the direction comes from the placed points.
Eigen::Vector2d apex(const Eigen::Vector2d& pa, const Eigen::Vector2d& pb, double lab, double la, double lb) {
  Eigen::Vector2d e = pb - pa;
  const double n = e.norm();
  e = n > 0.0 ? Eigen::Vector2d(e / n) : Eigen::Vector2d(1.0, 0.0);
  const double along = (lab * lab + la * la - lb * lb) / (2.0 * lab);
  const double height = twice_area(lab, la, lb) / lab;
  return pa + along * e + height * Eigen::Vector2d(-e.y(), e.x());
}

Status check_lengths(const Chart& chart, const std::vector<std::array<double, 3>>& lengths) {
  if (lengths.size() != chart.triangles.size())
    return fail(Errc::invalid_argument, "layout: one length triple per triangle is required");
  for (const std::array<double, 3>& l : lengths) {
    for (double x : l)
      if (!std::isfinite(x) || !(x > 0.0)) return fail(Errc::unprocessable, "layout: a non-positive edge length");
    if (!(l[0] < l[1] + l[2] && l[1] < l[2] + l[0] && l[2] < l[0] + l[1]) || !(twice_area(l[0], l[1], l[2]) > 0.0))
      return fail(Errc::unprocessable, "layout: edge lengths violate the triangle inequality");
  }
  return {};
}

}  // namespace

Result<std::vector<Eigen::Vector2d>> layout_from_lengths(const Chart& chart,
                                                          const std::vector<std::array<double, 3>>& lengths,
                                                          RunContext& run) {
  if (chart.triangles.empty()) return fail(Errc::invalid_argument, "layout: the chart has no triangles");
  const std::size_t n = chart.positions.size();
  for (const Triangle& t : chart.triangles)
    for (VertexIndex v : t)
      if (v >= n) return fail(Errc::invalid_argument, "layout: a triangle index is out of range");
  UNFOLD_RETURN_IF_ERROR(check_lengths(chart, lengths));

  std::vector<HalfEdge> half_edges;
  half_edges.reserve(3 * chart.triangles.size());
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      half_edges.push_back({key_of(chart.triangles[f][k], chart.triangles[f][(k + 1) % 3]), f});
  std::sort(half_edges.begin(), half_edges.end(),
            [](const HalfEdge& a, const HalfEdge& b) { return a.key != b.key ? a.key < b.key : a.face < b.face; });
  for (std::size_t i = 1; i < half_edges.size(); ++i)
    if (half_edges[i].key == half_edges[i - 1].key)
      return fail(Errc::unprocessable, "layout: a non-manifold or inconsistently oriented edge");
  auto twin_face = [&](VertexIndex from, VertexIndex to) -> std::uint32_t {
    const std::uint64_t key = key_of(to, from);
    const auto it = std::lower_bound(half_edges.begin(), half_edges.end(), key,
                                     [](const HalfEdge& h, std::uint64_t k) { return h.key < k; });
    return it != half_edges.end() && it->key == key ? it->face : kNone;
  };

  std::vector<Eigen::Vector2d> uv(n, Eigen::Vector2d::Zero());
  std::vector<char> placed(n, 0);
  std::vector<char> visited(chart.triangles.size(), 0);
  std::vector<std::uint32_t> queue;
  queue.reserve(chart.triangles.size());

  const Triangle& seed = chart.triangles.front();
  const std::array<double, 3>& ls = lengths.front();
  uv[seed[0]] = Eigen::Vector2d::Zero();
  uv[seed[1]] = Eigen::Vector2d(ls[0], 0.0);
  uv[seed[2]] = apex(uv[seed[0]], uv[seed[1]], ls[0], ls[2], ls[1]);
  placed[seed[0]] = placed[seed[1]] = placed[seed[2]] = 1;
  visited[0] = 1;
  queue.push_back(0);

  for (std::size_t head = 0; head < queue.size(); ++head) {
    if (head % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const Triangle& t = chart.triangles[queue[head]];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t g = twin_face(t[k], t[(k + 1) % 3]);
      if (g == kNone || visited[g]) continue;
      visited[g] = 1;
      queue.push_back(g);
      // In g the shared edge runs t[k+1] -> t[k]; its corner c after that edge is the new vertex.
      const Triangle& s = chart.triangles[g];
      int c = 0;
      while (s[c] != t[(k + 1) % 3]) ++c;  // s[c] = t[k+1], s[c+1] = t[k], s[c+2] = the apex
      const VertexIndex a = s[c], b = s[(c + 1) % 3], x = s[(c + 2) % 3];
      if (placed[x]) continue;
      const std::array<double, 3>& l = lengths[g];
      uv[x] = apex(uv[a], uv[b], l[c], l[(c + 2) % 3], l[(c + 1) % 3]);
      placed[x] = 1;
    }
  }
  if (queue.size() != chart.triangles.size())
    return fail(Errc::unprocessable, "layout: the triangles are not edge-connected");
  return uv;
}

}  // namespace unfold
