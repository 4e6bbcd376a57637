#include "param/intrinsic_delaunay.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_set>

namespace unfold::param_detail {
namespace {

constexpr double kDelaunaySlack = 1e-12;      //!< opposite angles may exceed pi by this before a flip
constexpr std::size_t kCheckEvery = 1 << 14;  //!< edge checks between two polls of run.check()

std::uint64_t undirected(VertexIndex a, VertexIndex b) {
  return a < b ? (std::uint64_t{a} << 32) | b : (std::uint64_t{b} << 32) | a;
}

//! The angle at corner k of a triangle with lengths l (edge k = corner k -> k+1), from the half-angle
//! formula.
double corner_angle(const std::array<double, 3>& l, int k) {
  const double s = 0.5 * (l[0] + l[1] + l[2]);
  const double opposite = s - l[(k + 1) % 3], b = s - l[k], c = s - l[(k + 2) % 3];
  return 2.0 * std::atan2(std::sqrt(std::max(b * c, 0.0)), std::sqrt(std::max(s * opposite, 0.0)));
}

//! The apex of a triangle over the base (0,0)-(base,0) with the given distances to both ends, above the base.
Eigen::Vector2d apex(double base, double to_first, double to_second) {
  const double x = (base * base + to_first * to_first - to_second * to_second) / (2.0 * base);
  return Eigen::Vector2d(x, std::sqrt(std::max(to_first * to_first - x * x, 0.0)));
}

struct Mesh {
  std::vector<Triangle> tri;
  std::vector<std::array<double, 3>> len;
  std::vector<std::uint32_t> twin;  //!< half-edge 3f+k (edge t[k] -> t[k+1]) -> opposite half-edge, or kNone
  //! undirected vertex pairs, to refuse flips that would duplicate one; only looked up, never iterated (so
  //! its order cannot reach the result), and hashed: the ordered set cost ~1 s of a 1M-triangle chart.
  std::unordered_set<std::uint64_t> edges;
};

std::uint32_t face_of(std::uint32_t h) { return h / 3; }
int corner_of(std::uint32_t h) { return static_cast<int>(h % 3); }

bool is_delaunay(const Mesh& m, std::uint32_t h) {
  const std::uint32_t g = m.twin[h];
  if (g == kNone) return true;
  const double alpha = corner_angle(m.len[face_of(h)], (corner_of(h) + 2) % 3);
  const double beta = corner_angle(m.len[face_of(g)], (corner_of(g) + 2) % 3);
  return alpha + beta <= std::numbers::pi + kDelaunaySlack;
}

//! Flips the edge of half-edge h: (a, b, c) + (b, a, d) -> (c, a, d) + (d, b, c). False when refused.
bool flip(Mesh& m, std::uint32_t h) {
  const std::uint32_t hf = face_of(h), hg = face_of(m.twin[h]);
  const int k = corner_of(h), j = corner_of(m.twin[h]);
  const Triangle f = m.tri[hf], g = m.tri[hg];
  const VertexIndex a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3], d = g[(j + 2) % 3];
  if (c == d || m.edges.count(undirected(c, d))) return false;
  const double ab = m.len[hf][k], bc = m.len[hf][(k + 1) % 3], ca = m.len[hf][(k + 2) % 3];
  const double ad = m.len[hg][(j + 1) % 3], db = m.len[hg][(j + 2) % 3];
  // Unfold both triangles over a -> b: c above the base, d below it.
  const Eigen::Vector2d pc = apex(ab, ca, bc);
  Eigen::Vector2d pd = apex(ab, ad, db);
  pd.y() = -pd.y();
  const double cd = (pc - pd).norm();
  // Outer half-edges and their twins before rewriting: c->a and b->c of f, a->d and d->b of g.
  const std::uint32_t ca_twin = m.twin[3 * hf + (k + 2) % 3], bc_twin = m.twin[3 * hf + (k + 1) % 3];
  const std::uint32_t ad_twin = m.twin[3 * hg + (j + 1) % 3], db_twin = m.twin[3 * hg + (j + 2) % 3];
  m.tri[hf] = {c, a, d};
  m.len[hf] = {ca, ad, cd};
  m.tri[hg] = {d, b, c};
  m.len[hg] = {db, bc, cd};
  auto link = [&](std::uint32_t x, std::uint32_t y) {
    m.twin[x] = y;
    if (y != kNone) m.twin[y] = x;
  };
  link(3 * hf + 0, ca_twin);
  link(3 * hf + 1, ad_twin);
  link(3 * hg + 0, db_twin);
  link(3 * hg + 1, bc_twin);
  link(3 * hf + 2, 3 * hg + 2);
  m.edges.erase(undirected(a, b));
  m.edges.insert(undirected(c, d));
  return true;
}

}  // namespace

Result<IntrinsicTriangulation> intrinsic_delaunay(std::vector<Triangle> triangles,
                                                  std::vector<std::array<double, 3>> lengths,
                                                  RunContext& run) {
  if (lengths.size() != triangles.size())
    return fail(Errc::invalid_argument, "intrinsic_delaunay: one length triple per triangle is required");
  Mesh m{std::move(triangles), std::move(lengths), {}, {}};
  const auto nh = static_cast<std::uint32_t>(3 * m.tri.size());
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(nh);
  m.edges.reserve(nh);
  for (std::uint32_t h = 0; h < nh; ++h) {
    const VertexIndex from = m.tri[face_of(h)][corner_of(h)], to = m.tri[face_of(h)][(corner_of(h) + 1) % 3];
    keyed.emplace_back((std::uint64_t{from} << 32) | to, h);
    m.edges.insert(undirected(from, to));
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t i = 1; i < keyed.size(); ++i)
    if (keyed[i].first == keyed[i - 1].first)
      return fail(Errc::unprocessable, "intrinsic_delaunay: a non-manifold or inconsistently oriented edge");
  m.twin.assign(nh, kNone);
  for (const auto& [key, h] : keyed) {
    const std::uint64_t reverse = (key << 32) | (key >> 32);
    const auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(reverse, std::uint32_t{0}));
    if (it != keyed.end() && it->first == reverse) m.twin[h] = it->second;
  }

  // A FIFO of half-edges to check (one per edge, the smaller of the pair), seeded in index order.
  std::vector<std::uint32_t> queue;
  std::vector<char> queued(nh, 0);
  auto push = [&](std::uint32_t h) {
    const std::uint32_t g = m.twin[h];
    if (g == kNone) return;
    const std::uint32_t lo = std::min(h, g);
    if (!queued[lo]) queued[lo] = 1, queue.push_back(lo);
  };
  for (std::uint32_t h = 0; h < nh; ++h) push(h);
  IntrinsicTriangulation out;
  const std::size_t max_flips = 50 * static_cast<std::size_t>(nh) + 100;  // the algorithm terminates; a guard
  for (std::size_t head = 0; head < queue.size(); ++head) {
    if (head % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const std::uint32_t h = queue[head];
    queued[h] = 0;
    if (is_delaunay(m, h)) continue;
    const std::uint32_t f = face_of(h), g = face_of(m.twin[h]);
    if (!flip(m, h)) continue;
    if (static_cast<std::size_t>(++out.flips) > max_flips)
      return fail(Errc::internal, "intrinsic_delaunay: too many flips");
    for (int k = 0; k < 2; ++k) push(3 * f + k), push(3 * g + k);  // the four outer edges of the quad
  }
  out.triangles = std::move(m.tri);
  out.lengths = std::move(m.len);
  return out;
}

}  // namespace unfold::param_detail
