#include "param/layout_from_lengths.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

namespace unfold {
namespace {

constexpr std::size_t kCheckEvery = 1 << 14;
constexpr double kPi = std::numbers::pi;  //!< triangles placed between two polls of run.check()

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

//! The angle at corner k of a triangle with lengths l (edge k = corner k -> k+1), from the half-angle
//! formula, accurate for needles and near-flat corners alike.
double corner_angle(const std::array<double, 3>& l, int k) {
  const double s = 0.5 * (l[0] + l[1] + l[2]);
  const double opposite = s - l[(k + 1) % 3], b = s - l[k], c = s - l[(k + 2) % 3];
  return 2.0 * std::atan2(std::sqrt(std::max(b * c, 0.0)), std::sqrt(std::max(s * opposite, 0.0)));
}

//! Direction (angle in UV) of edge k of a triangle whose edge 0 has direction phi0: turning left by
//! pi - (interior angle) at each corner passed.
double edge_direction(const std::array<double, 3>& l, double phi0, int k) {
  double phi = phi0;
  for (int j = 1; j <= k; ++j) phi += kPi - corner_angle(l, j);
  return std::remainder(phi, 2.0 * kPi);
}

Eigen::Vector2d unit(double phi) { return Eigen::Vector2d(std::cos(phi), std::sin(phi)); }

Status check_lengths(const Chart& chart, const std::vector<std::array<double, 3>>& lengths) {
  if (lengths.size() != chart.triangles.size())
    return fail(Errc::invalid_argument, "layout: one length triple per triangle is required");
  for (const std::array<double, 3>& l : lengths) {
    for (double x : l)
      if (!std::isfinite(x) || !(x > 0.0))
        return fail(Errc::unprocessable, "layout: a non-positive edge length");
    if (!(l[0] < l[1] + l[2] && l[1] < l[2] + l[0] && l[2] < l[0] + l[1]) ||
        !(twice_area(l[0], l[1], l[2]) > 0.0))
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
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& a, const HalfEdge& b) {
    return a.key != b.key ? a.key < b.key : a.face < b.face;
  });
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

  // Every triangle's edge 0 direction: angles are propagated across edges, and each new vertex is placed
  // from one placed vertex along its edge's direction. Rounding then grows linearly with the breadth-first
  // depth; placing apexes from the two base positions instead amplifies it exponentially on large charts.
  std::vector<double> phi0(chart.triangles.size(), 0.0);
  const Triangle& seed = chart.triangles.front();
  const std::array<double, 3>& ls = lengths.front();
  uv[seed[0]] = Eigen::Vector2d::Zero();
  uv[seed[1]] = Eigen::Vector2d(ls[0], 0.0);
  uv[seed[2]] = uv[seed[1]] + ls[1] * unit(edge_direction(ls, 0.0, 1));
  placed[seed[0]] = placed[seed[1]] = placed[seed[2]] = 1;
  visited[0] = 1;
  queue.push_back(0);

  for (std::size_t head = 0; head < queue.size(); ++head) {
    if (head % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const std::uint32_t f = queue[head];
    const Triangle& t = chart.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t g = twin_face(t[k], t[(k + 1) % 3]);
      if (g == kNone || visited[g]) continue;
      visited[g] = 1;
      queue.push_back(g);
      // In g the shared edge is edge c, running s[c] = t[k+1] -> s[c+1] = t[k], opposite to t's edge k.
      const Triangle& s = chart.triangles[g];
      int c = 0;
      while (s[c] != t[(k + 1) % 3]) ++c;
      const std::array<double, 3>& l = lengths[g];
      const double shared = std::remainder(edge_direction(lengths[f], phi0[f], k) + kPi, 2.0 * kPi);
      phi0[g] = std::remainder(shared - edge_direction(l, 0.0, c), 2.0 * kPi);
      const VertexIndex b = s[(c + 1) % 3], x = s[(c + 2) % 3];
      if (placed[x]) continue;
      uv[x] = uv[b] + l[(c + 1) % 3] * unit(edge_direction(l, phi0[g], (c + 1) % 3));
      placed[x] = 1;
    }
  }
  if (queue.size() != chart.triangles.size())
    return fail(Errc::unprocessable, "layout: the triangles are not edge-connected");
  return uv;
}

}  // namespace unfold
