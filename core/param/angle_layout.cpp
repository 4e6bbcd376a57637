#include "param/angle_layout.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>

#include "param/sparse_solver.h"

namespace unfold::param_detail {
namespace {

//! Iterative refinement steps after the first solve (each: one residual and one back-solve).
constexpr int kRefinements = 2;
//! Triangles between two polls of the run context.
constexpr std::size_t kPollEvery = 65536;

//! Two boundary vertices far apart in 3D: two farthest-point sweeps from the first boundary vertex.
std::array<VertexIndex, 2> choose_pins(const Chart& chart, const std::vector<VertexIndex>& boundary) {
  auto farthest = [&](VertexIndex from) {
    VertexIndex best = from;
    double best_d = -1.0;
    for (VertexIndex v : boundary) {
      const double d = (chart.positions[v] - chart.positions[from]).squaredNorm();
      if (d > best_d) best_d = d, best = v;
    }
    return best;
  };
  const VertexIndex a = farthest(boundary.front());
  return {a, farthest(a)};
}

//! One undirected edge of the energy: cot / 4 |z_lo - z_hi|^2 summed over its triangles, and on the boundary
//! the direction it runs in (the chart on its left), for the signed area term.
struct Edge {
  VertexIndex lo = 0, hi = 0;
  int count = 0;        //!< triangles using the edge: 1 on the boundary
  bool forward = true;  //!< on the boundary: runs lo -> hi
  double weight = 0.0;  //!< sum of cot(opposite angle) / 4
};

Result<std::vector<Edge>> collect_edges(const Chart& chart, const std::vector<double>& angles,
                                        RunContext& run) {
  struct Key {
    std::uint64_t key;  //!< (lo << 32) | hi
    std::uint32_t seq;  //!< 3 * triangle + opposite corner, the tie-break that fixes the summation order
  };
  std::vector<Key> keys;
  keys.reserve(3 * chart.triangles.size());
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t i = chart.triangles[f][(k + 1) % 3], j = chart.triangles[f][(k + 2) % 3];
      keys.push_back({i < j ? (i << 32) | j : (j << 32) | i, 3 * f + static_cast<std::uint32_t>(k)});
    }
  std::sort(keys.begin(), keys.end(),
            [](const Key& a, const Key& b) { return a.key != b.key ? a.key < b.key : a.seq < b.seq; });
  UNFOLD_RETURN_IF_ERROR(run.check());
  std::vector<Edge> edges;
  for (const Key& k : keys) {
    if (edges.empty() || ((std::uint64_t{edges.back().lo} << 32) | edges.back().hi) != k.key)
      edges.push_back({static_cast<VertexIndex>(k.key >> 32), static_cast<VertexIndex>(k.key & 0xFFFFFFFFu)});
    Edge& e = edges.back();
    const std::uint32_t f = k.seq / 3, corner = k.seq % 3;
    const double* a = &angles[3 * f];
    const double sum = a[0] + a[1] + a[2];
    e.weight += 0.25 / std::tan(a[corner] * std::numbers::pi / sum);
    e.forward = chart.triangles[f][(corner + 1) % 3] == e.lo;
    ++e.count;
  }
  return edges;
}

//! The normal equations of the free unknowns, Q_ff x_f = -Q_fp x_p, x = (u0, v0, u1, v1, ...).
struct System {
  Eigen::SparseMatrix<double> lower;     //!< lower triangle of Q_ff
  Eigen::VectorXd rhs;                   //!< -Q_fp x_p
  std::vector<std::int64_t> free_index;  //!< unknown 2v+c -> row, or -1 when pinned or unused
};

System assemble(const Chart& chart, const std::vector<Edge>& edges, const std::array<VertexIndex, 2>& pins,
                const std::vector<Eigen::Vector2d>& pinned_uv) {
  const std::size_t n = chart.positions.size();
  std::vector<char> used(n, 0);
  for (const Triangle& t : chart.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  System s;
  s.free_index.assign(2 * n, -1);
  std::int64_t rows = 0;
  for (std::size_t v = 0; v < n; ++v)
    if (used[v] && v != pins[0] && v != pins[1])
      s.free_index[2 * v] = rows++, s.free_index[2 * v + 1] = rows++;
  std::vector<double> diagonal(static_cast<std::size_t>(rows), 0.0);
  s.rhs = Eigen::VectorXd::Zero(rows);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(2 * edges.size() + static_cast<std::size_t>(rows));
  auto fixed = [&](std::size_t r) { return pinned_uv[r / 2][static_cast<int>(r % 2)]; };
  // The symmetric entry Q(r, c) = Q(c, r), r != c: into the lower triangle or, with a pinned side, the rhs.
  auto entry = [&](std::size_t r, std::size_t c, double value) {
    const std::int64_t fr = s.free_index[r], fc = s.free_index[c];
    if (fr >= 0 && fc >= 0)
      triplets.emplace_back(std::max(fr, fc), std::min(fr, fc), value);
    else if (fr >= 0)
      s.rhs[fr] -= value * fixed(c);
    else if (fc >= 0)
      s.rhs[fc] -= value * fixed(r);
  };
  auto diag = [&](std::size_t r, double value) {
    if (s.free_index[r] >= 0) diagonal[static_cast<std::size_t>(s.free_index[r])] += value;
  };
  for (const Edge& e : edges) {
    const std::size_t ul = 2 * std::size_t{e.lo}, vl = ul + 1, uh = 2 * std::size_t{e.hi}, vh = uh + 1;
    diag(ul, e.weight), diag(vl, e.weight), diag(uh, e.weight), diag(vh, e.weight);
    entry(uh, ul, -e.weight);
    entry(vh, vl, -e.weight);
    if (e.count == 1) {  // -A = -1/2 sum over boundary edges i -> j of (u_i v_j - u_j v_i)
      const double sign = e.forward ? 1.0 : -1.0;  // +: i = lo, j = hi
      entry(ul, vh, -0.25 * sign);
      entry(uh, vl, 0.25 * sign);
    }
  }
  for (std::int64_t r = 0; r < rows; ++r) triplets.emplace_back(r, r, diagonal[static_cast<std::size_t>(r)]);
  s.lower.resize(rows, rows);
  s.lower.setFromTriplets(triplets.begin(), triplets.end());
  return s;
}

}  // namespace

Result<ChartUv> layout_from_angles(const Chart& chart, const std::vector<double>& angles,
                                   const std::vector<VertexIndex>& boundary, std::string_view method,
                                   RunContext& run) {
  const std::string name(method);
  if (angles.size() != 3 * chart.triangles.size())
    return fail(Errc::internal, name + ": one angle per corner expected");
  if (boundary.empty()) return fail(Errc::unprocessable, name + ": the chart has no boundary");
  const std::array<VertexIndex, 2> pins = choose_pins(chart, boundary);
  const double distance = (chart.positions[pins[0]] - chart.positions[pins[1]]).norm();
  if (pins[0] == pins[1] || !(distance > 0.0))
    return fail(Errc::unprocessable, name + ": the chart has no extent (all boundary vertices coincide)");

  std::vector<Eigen::Vector2d> uv(chart.positions.size(), Eigen::Vector2d::Zero());  // unused: on pin 0
  uv[pins[1]] = Eigen::Vector2d(distance, 0.0);
  auto edges = collect_edges(chart, angles, run);
  if (!edges) return std::unexpected(edges.error());
  const System system = assemble(chart, *edges, pins, uv);
  UNFOLD_RETURN_IF_ERROR(run.check());
  ChartUv out;
  out.iterations = 1;
  if (system.rhs.size() > 0) {
    SparseSpdSolver solver;
    UNFOLD_RETURN_IF_ERROR(solver.factor(system.lower));
    Eigen::VectorXd x = Eigen::VectorXd::Zero(system.rhs.size()), r = system.rhs;
    for (int step = 0; step <= kRefinements; ++step) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      auto d = solver.solve(r);
      if (!d) return std::unexpected(d.error());
      if (!d->allFinite())
        return fail(Errc::unprocessable, name + ": the layout solve produced non-finite UVs");
      x += *d;
      r = system.rhs - system.lower.selfadjointView<Eigen::Lower>() * x;
    }
    const double rhs_norm = system.rhs.norm();
    out.residual = rhs_norm > 0.0 ? r.norm() / rhs_norm : r.norm();
    for (std::size_t v = 0; v < uv.size(); ++v)
      if (system.free_index[2 * v] >= 0)
        uv[v] = Eigen::Vector2d(x[system.free_index[2 * v]], x[system.free_index[2 * v + 1]]);
  }
  out.uv = std::move(uv);
  return out;
}

}  // namespace unfold::param_detail
