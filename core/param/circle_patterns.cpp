#include "param/circle_patterns.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "param/cetm.h"
#include "param/chart_util.h"
#include "param/clausen.h"
#include "param/intrinsic_delaunay.h"
#include "param/layout_from_lengths.h"
#include "param/sparse_solver.h"

namespace unfold {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kMaxActiveSetRounds = 30;    //!< re-solves of the angle system while edges leave their bounds
constexpr int kMaxHalvings = 40;           //!< line-search halvings before a Newton step is given up
constexpr double kSmallStep = 1.0 / 1024;  //!< an accepted step below this fraction of Newton's is small
constexpr int kMaxSmallSteps = 4;          //!< this many small steps in a row: stalled, give up
constexpr double kArmijo = 1e-4;           //!< sufficient decrease, as a fraction of the predicted decrease
constexpr double kEnergyRounding =
    1e-13;  //!< energy changes below this (relative to its magnitude) are noise
constexpr std::size_t kCheckEvery = 1 << 15;  //!< edges between two polls of run.check()

//! An undirected edge with the triangles on its two sides; f1 = kNone on the boundary.
struct Edge {
  VertexIndex a = 0, b = 0;
  std::uint32_t f0 = kNone, f1 = kNone;
};

//! The combinatorics: edges, each triangle's edge opposite each corner, interior vertices numbered.
struct Topology {
  std::vector<Edge> edges;
  std::vector<std::array<std::uint32_t, 3>> opposite;  //!< triangle corner k -> edge (t[k+1], t[k+2])
  std::vector<std::int64_t> interior_index;            //!< constrained vertex -> constraint row, else -1
  std::int64_t interior = 0;                           //!< constrained vertices (rows before the global one)
  std::vector<double> angle_sum;                       //!< per constrained vertex: its target angle sum
  std::vector<int> corners;                            //!< per vertex: triangles using it
  bool free_boundary = true;  //!< boundary vertices unconstrained, plus the global row
};

//! `boundary_sums`: empty for a free boundary, else the target angle sum of every vertex (interior ones 2pi).
Result<Topology> build_topology(const Chart& chart, const std::vector<double>& boundary_sums) {
  auto loop = param_detail::disc_boundary_loop(chart, "circle_patterns");
  if (!loop) return std::unexpected(loop.error());
  struct Side {
    std::uint64_t key;
    std::uint32_t face;
    int corner;
  };
  std::vector<Side> sides;
  sides.reserve(3 * chart.triangles.size());
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t i = chart.triangles[f][(k + 1) % 3], j = chart.triangles[f][(k + 2) % 3];
      sides.push_back({i < j ? (i << 32) | j : (j << 32) | i, f, k});
    }
  std::sort(sides.begin(), sides.end(),
            [](const Side& x, const Side& y) { return x.key != y.key ? x.key < y.key : x.face < y.face; });
  Topology topo;
  topo.opposite.resize(chart.triangles.size());
  for (std::size_t s = 0; s < sides.size(); ++s) {
    if (s == 0 || sides[s].key != sides[s - 1].key) {
      topo.edges.push_back({static_cast<VertexIndex>(sides[s].key >> 32),
                            static_cast<VertexIndex>(sides[s].key & 0xFFFFFFFFu), sides[s].face, kNone});
    } else {
      topo.edges.back().f1 = sides[s].face;  // disc_boundary_loop guarantees at most two sides
    }
    topo.opposite[sides[s].face][sides[s].corner] = static_cast<std::uint32_t>(topo.edges.size() - 1);
  }
  std::vector<char> constrained = param_detail::used_vertices(chart);
  topo.free_boundary = boundary_sums.empty();
  if (topo.free_boundary)
    for (VertexIndex v : *loop) constrained[v] = 0;
  topo.interior_index.assign(chart.positions.size(), -1);
  topo.angle_sum.assign(chart.positions.size(), 2.0 * kPi);
  topo.corners.assign(chart.positions.size(), 0);
  for (const Triangle& t : chart.triangles)
    for (VertexIndex v : t) ++topo.corners[v];
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    if (constrained[v]) {
      topo.interior_index[v] = topo.interior++;
      if (!topo.free_boundary) topo.angle_sum[v] = boundary_sums[v];
    }
  return topo;
}

//! The 3D edge lengths of every triangle, edge k = (t[k], t[k+1]).
std::vector<std::array<double, 3>> edge_lengths(const Chart& chart) {
  std::vector<std::array<double, 3>> lengths(chart.triangles.size());
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Triangle& t = chart.triangles[f];
      lengths[f][k] = (chart.positions[t[(k + 1) % 3]] - chart.positions[t[k]]).norm();
    }
  return lengths;
}

//! The corner angles of every triangle from its lengths (half-angle formula, corner k faces edge k+1);
//! unprocessable for a degenerate triangle.
Result<std::vector<std::array<double, 3>>> corner_angles(const std::vector<std::array<double, 3>>& lengths) {
  std::vector<std::array<double, 3>> angles(lengths.size());
  for (std::size_t f = 0; f < lengths.size(); ++f) {
    const std::array<double, 3>& l = lengths[f];
    const double s = 0.5 * (l[0] + l[1] + l[2]);
    for (int k = 0; k < 3; ++k) {
      const double opposite = s - l[(k + 1) % 3], b = s - l[k], c = s - l[(k + 2) % 3];
      angles[f][k] = opposite > 0.0 && b > 0.0 && c > 0.0
                         ? 2.0 * std::atan2(std::sqrt(b * c), std::sqrt(s * opposite))
                         : 0.0;
      if (!(angles[f][k] > 0.0 && angles[f][k] < kPi))
        return fail(Errc::unprocessable,
                    "circle_patterns: triangle " + std::to_string(f) + " is degenerate in 3D");
    }
  }
  return angles;
}

//! The constraints on theta. A vertex's angle sum is (#triangles at it) pi - sum of theta over its edges, so
//! per constrained vertex: -sum_e theta_e = target - corners pi (interior: target 2pi); with a free boundary
//! a last row sum theta = pi #triangles (implied by the vertex rows when every vertex is constrained). A's
//! column for an edge: -1 in its constrained endpoints' rows, +1 in the last.
struct AngleConstraints {
  const Chart* chart = nullptr;
  const Topology* topo = nullptr;
  std::int64_t rows = 0, global = 0;

  //! b - A theta, accumulated in long double (the last row sums every edge).
  Eigen::VectorXd residual(const std::vector<double>& theta) const {
    std::vector<long double> r(static_cast<std::size_t>(rows), 0.0L);
    for (VertexIndex v = 0; v < chart->positions.size(); ++v)
      if (topo->interior_index[v] >= 0)
        r[static_cast<std::size_t>(topo->interior_index[v])] =
            static_cast<long double>(topo->angle_sum[v]) - static_cast<long double>(kPi) * topo->corners[v];
    if (topo->free_boundary)
      r[static_cast<std::size_t>(global)] = static_cast<long double>(kPi) * chart->triangles.size();
    for (std::size_t e = 0; e < topo->edges.size(); ++e) {
      for (const VertexIndex v : {topo->edges[e].a, topo->edges[e].b})
        if (topo->interior_index[v] >= 0) r[static_cast<std::size_t>(topo->interior_index[v])] += theta[e];
      if (topo->free_boundary) r[static_cast<std::size_t>(global)] -= theta[e];
    }
    Eigen::VectorXd out(rows);
    for (std::int64_t i = 0; i < rows; ++i) out[i] = static_cast<double>(r[static_cast<std::size_t>(i)]);
    return out;
  }

  //! (A A^T) restricted to the free edges' columns, split as [B c; c^T d]: B over the vertex rows (sparse,
  //! lower triangle), c the coupling with the last row (dense), d its diagonal. Factoring B alone keeps the
  //! dense row out of CHOLMOD (it made the 1M-triangle factorization several times slower).
  struct Normal {
    Eigen::SparseMatrix<double> vertex_block;
    Eigen::VectorXd coupling;
    double last = 0.0;
  };
  //! `ridge` is added to B's diagonal (see kRidge).
  Normal normal_matrix(const std::vector<char>& fixed, double ridge) const {
    Normal n;
    n.coupling = Eigen::VectorXd::Zero(global);
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(3 * topo->edges.size() + static_cast<std::size_t>(global));
    if (ridge > 0.0)
      for (std::int64_t i = 0; i < global; ++i) triplets.emplace_back(i, i, ridge);
    for (std::size_t e = 0; e < topo->edges.size(); ++e) {
      // A fixed edge keeps its entries, as zeros: B's pattern stays that of every edge, analysed once.
      const double w = fixed[e] ? 0.0 : 1.0;
      const std::int64_t ra = topo->interior_index[topo->edges[e].a],
                         rb = topo->interior_index[topo->edges[e].b];
      if (topo->free_boundary) n.last += w;
      for (const std::int64_t ri : {ra, rb}) {
        if (ri < 0) continue;
        triplets.emplace_back(ri, ri, w);
        if (topo->free_boundary) n.coupling[ri] -= w;
      }
      if (ra >= 0 && rb >= 0) triplets.emplace_back(std::max(ra, rb), std::min(ra, rb), w);
    }
    n.vertex_block.resize(global, global);
    n.vertex_block.setFromTriplets(triplets.begin(), triplets.end());
    return n;
  }

  //! theta += A^T lambda on the free edges.
  void apply(const Eigen::VectorXd& lambda, const std::vector<char>& fixed,
             std::vector<double>& theta) const {
    for (std::size_t e = 0; e < topo->edges.size(); ++e) {
      if (fixed[e]) continue;
      const std::int64_t ra = topo->interior_index[topo->edges[e].a],
                         rb = topo->interior_index[topo->edges[e].b];
      double d = lambda[global];
      if (ra >= 0) d -= lambda[ra];
      if (rb >= 0) d -= lambda[rb];
      theta[e] += d;
    }
  }
};

constexpr int kRefinements = 3;  //!< extra residual solves: the constraint rows must hold to rounding
//! With cocircular edges fixed at pi the free edges of a grid of cyclic quads form a bipartite graph, and
//! the vertex rows are dependent (their alternating sum has no free edge): A A^T is singular, and on data
//! rounded to floats (a cyclic quad mesh is cocircular only to ~1e-7) slightly inconsistent. This ridge on
//! its diagonal makes it definite; A^T lambda does not see the null direction, so theta is the
//! least-squares solution (exact wherever the rows are independent: the refinements remove the ridge's
//! bias), and the rows' inconsistency is left spread evenly over the vertices.
constexpr double kRidge = 1e-9;
//! An interior edge whose 3D angle is within this of pi (radians) joins two cocircular triangles (float
//! coordinates leave ~1e-5 on a 1M-triangle grid): it is set to pi and its triangles merged. Edges nearer
//! pi than min_angle but farther than this are clamped as before: merging the whole band (1e-3) on a height
//! field over a grid took 20 active-set rounds and stiff Newton steps (3 min against 50 s).
constexpr double kCocircularSlack = 1e-4;
//! Vertex rows may miss their angle sum by this much (radians) after the solve: the inconsistency of a
//! cyclic quad grid in floats, spread over its vertices, is orders of magnitude smaller; a vertex whose
//! edges are all cocircular misses it by O(1).
constexpr double kFlatnessSlack = 1e-6;

//! Step 1's result: the intersection angles, and which interior edges join two cocircular triangles.
struct Angles {
  std::vector<double> theta;
  std::vector<char> cocircular;  //!< per edge: theta = pi, its two triangles share one circle (merged)
};

//! Checks that the vertex rows hold (to kFlatnessSlack) and, when cocircular edges left them slightly
//! inconsistent, restores sum theta = pi #triangles exactly (spread over the free edges): the radii problem
//! has no solution without it (its gradient sums to pi #triangles - sum theta).
Result<Angles> finish_angles(const Chart& chart, const AngleConstraints& constraints,
                             const std::vector<char>& fixed, bool any_cocircular, Angles out) {
  const Eigen::VectorXd r = constraints.residual(out.theta);
  if (r.size() > 0 && !(r.cwiseAbs().maxCoeff() <= kFlatnessSlack))
    return fail(Errc::unprocessable,
                "circle_patterns: the angle constraints cannot be met with the cocircular and clamped edges "
                "fixed (a vertex with too much curvature for its free edges)");
  if (!any_cocircular) return out;
  long double deficit = static_cast<long double>(kPi) * chart.triangles.size();
  std::size_t free_edges = 0;
  for (std::size_t e = 0; e < out.theta.size(); ++e) {
    deficit -= out.theta[e];
    free_edges += fixed[e] ? 0 : 1;
  }
  if (free_edges == 0) return out;
  const double share = static_cast<double>(deficit / static_cast<long double>(free_edges));
  for (std::size_t e = 0; e < out.theta.size(); ++e)
    if (!fixed[e]) out.theta[e] += share;
  return out;
}

//! Step 1: intersection angles closest to the 3D ones under the flatness constraints (see the header).
//! An interior edge whose 3D angle is pi up to kCocircularSlack is not clamped but fixed at pi: its two
//! triangles are cocircular (the rectangles of a regular grid) and share one circle, as in the paper,
//! instead of a kite of angle `margin` whose radii energy is stiff (1 / margin) and stalls Newton.
Result<Angles> intersection_angles(const Chart& chart, const Topology& topo,
                                   const std::vector<std::array<double, 3>>& angles, double margin,
                                   RunContext& run) {
  const std::size_t ne = topo.edges.size();
  std::vector<double> target(ne, 0.0);
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) target[topo.opposite[f][k]] += angles[f][k];

  const AngleConstraints constraints{&chart, &topo, topo.interior + 1, topo.interior};
  std::vector<char> fixed(ne, 0);
  Angles out{target, std::vector<char>(ne, 0)};
  std::vector<double>& theta = out.theta;
  // Puts edge e on its bound: cocircular (pi) for an interior edge past the upper one, else clamped.
  const auto bound = [&](std::size_t e, double value) {
    fixed[e] = 1;
    theta[e] = std::clamp(value, margin, kPi - margin);
  };
  const double merge_above = kPi - std::min(margin, kCocircularSlack);
  for (std::size_t e = 0; e < ne; ++e) {
    if (topo.edges[e].f1 != kNone && target[e] > merge_above) {
      fixed[e] = out.cocircular[e] = 1;
      theta[e] = kPi;
    }
    target[e] = std::clamp(target[e], margin, kPi - margin);  // a free edge starts within its bounds
  }
  bool any_cocircular = false;
  SparseSpdSolver solver;  // the pattern of B is the same in every round: analysed in the first only
  for (int round = 0; round < kMaxActiveSetRounds; ++round) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    for (std::size_t e = 0; e < ne; ++e)
      if (!fixed[e]) theta[e] = target[e];  // least squares from the targets, fixed edges on their bounds
    any_cocircular = std::find(out.cocircular.begin(), out.cocircular.end(), 1) != out.cocircular.end();
    const AngleConstraints::Normal normal = constraints.normal_matrix(fixed, any_cocircular ? kRidge : 0.0);
    // [B c; c^T d] lambda = r by the Schur complement of B: two solves with one factorization.
    Eigen::VectorXd y2 = Eigen::VectorXd::Zero(constraints.global);
    if (constraints.global > 0) {
      if (auto factored = solver.refactor(normal.vertex_block); !factored) {
        if (factored.error().code != Errc::unprocessable) return std::unexpected(factored.error());
        return fail(Errc::unprocessable,
                    "circle_patterns: the angle constraints cannot be met within the bounds (a vertex has "
                    "too much curvature for its edges)");
      }
      auto y = solver.solve(normal.coupling);
      if (!y) return std::unexpected(y.error());
      y2 = *y;
    }
    const double schur = normal.last - normal.coupling.dot(y2);
    if (topo.free_boundary && !(schur > 0.0))
      return fail(Errc::unprocessable, "circle_patterns: the angle constraints are degenerate");
    for (int step = 0; step <= kRefinements; ++step) {
      const Eigen::VectorXd r = constraints.residual(theta);
      Eigen::VectorXd lambda(constraints.rows);
      Eigen::VectorXd y1 = Eigen::VectorXd::Zero(constraints.global);
      if (constraints.global > 0) {
        auto y = solver.solve(r.head(constraints.global));
        if (!y) return std::unexpected(y.error());
        y1 = *y;
      }
      const double last =
          topo.free_boundary ? (r[constraints.global] - normal.coupling.dot(y1)) / schur : 0.0;
      lambda.head(constraints.global) = y1 - last * y2;
      lambda[constraints.global] = last;
      constraints.apply(lambda, fixed, theta);
    }
    bool violated = false;
    for (std::size_t e = 0; e < ne; ++e)
      if (!fixed[e] && !(theta[e] >= margin && theta[e] <= kPi - margin)) {
        bound(e, theta[e]);
        violated = true;
      }
    if (!violated) return finish_angles(chart, constraints, fixed, any_cocircular, std::move(out));
  }
  return fail(Errc::unprocessable, "circle_patterns: no intersection angles within the bounds were found");
}

//! The angle of triangle `own` at the corner opposite interior edge e: the kite half-angle at its circle's
//! centre, phi = atan2(sin theta, e^{-x} + cos theta) with x = rho_other - rho_own.
double kite_angle(double x, double theta) {
  return std::atan2(std::sin(theta), std::exp(-x) + std::cos(theta));
}

//! d phi / d x = sin theta / (2 (cosh x + cos theta)), the denominator written without cancellation.
double kite_weight(double x, double theta) {
  const double s = std::sinh(0.5 * x), c = std::cos(0.5 * theta);
  return std::sin(theta) / (4.0 * (s * s + c * c));
}

//! The circles: one per triangle, except that cocircular triangles (joined by a cocircular edge) share one,
//! the paper's merged faces (a cyclic polygon). An interior edge whose two sides share a circle is internal.
struct Circles {
  std::vector<std::uint32_t> of;  //!< triangle -> circle, numbered by first triangle (triangle 0 in circle 0)
  std::uint32_t count = 0;
  std::vector<char> internal;  //!< per edge: both sides in one circle (no kite, no unknown)
};

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t f) {
  while (parent[f] != f) f = parent[f] = parent[parent[f]];
  return f;
}

Circles merge_cocircular(std::size_t triangles, const Topology& topo, const std::vector<char>& cocircular) {
  std::vector<std::uint32_t> parent(triangles);
  for (std::uint32_t f = 0; f < triangles; ++f) parent[f] = f;
  for (std::size_t e = 0; e < topo.edges.size(); ++e)
    if (cocircular[e]) {
      const std::uint32_t x = find_root(parent, topo.edges[e].f0), y = find_root(parent, topo.edges[e].f1);
      parent[std::max(x, y)] = std::min(x, y);  // the root is the smallest triangle: deterministic
    }
  Circles c;
  c.of.assign(triangles, kNone);
  for (std::uint32_t f = 0; f < triangles; ++f) {
    const std::uint32_t root = find_root(parent, f);
    c.of[f] = root == f ? c.count++ : c.of[root];  // a root precedes its members
  }
  c.internal.assign(topo.edges.size(), 0);
  for (std::size_t e = 0; e < topo.edges.size(); ++e)
    c.internal[e] = topo.edges[e].f1 != kNone && c.of[topo.edges[e].f0] == c.of[topo.edges[e].f1];
  return c;
}

struct Radii {
  const Topology* topo = nullptr;
  const std::vector<double>* theta = nullptr;
  const Circles* circles = nullptr;
  //! per circle: pi per triangle minus the theta of its boundary and internal edges (an internal edge's
  //! two kite angles always sum to its theta)
  std::vector<double> constant;
};

//! The energy S(rho) over the circles and its gradient: pi - (angle sum) per circle.
struct Evaluation {
  double energy = 0.0, magnitude = 0.0;
  Eigen::VectorXd gradient;
};

//! True for an edge between two circles: a kite, a term of the energy.
bool is_kite(const Radii& p, std::size_t e) {
  return p.topo->edges[e].f1 != kNone && !p.circles->internal[e];
}

Result<Evaluation> evaluate(const Radii& p, const std::vector<double>& rho, RunContext& run) {
  Evaluation out;
  const std::size_t nc = p.circles->count;
  out.gradient = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nc));
  for (std::size_t c = 0; c < nc; ++c) {
    out.gradient[c] = p.constant[c];
    out.energy += p.constant[c] * rho[c];
    out.magnitude += std::abs(p.constant[c] * rho[c]);
  }
  for (std::size_t e = 0; e < p.topo->edges.size(); ++e) {
    if (e % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    if (!is_kite(p, e)) continue;
    const Edge& edge = p.topo->edges[e];
    const std::uint32_t c0 = p.circles->of[edge.f0], c1 = p.circles->of[edge.f1];
    const double theta = (*p.theta)[e], x = rho[c1] - rho[c0];
    const double term = -theta * rho[c1] + param_detail::im_dilog(std::exp(x), kPi - theta);
    out.energy += term;
    out.magnitude += std::abs(term);
    out.gradient[c0] -= kite_angle(x, theta);
    out.gradient[c1] -= kite_angle(-x, theta);
  }
  return out;
}

//! Lower triangle of the energy's Hessian (a weighted Laplacian of the circles' graph) without circle 0.
//! Its pattern depends on the topology only, so Newton analyses it once.
Eigen::SparseMatrix<double> hessian(const Radii& p, const std::vector<double>& rho) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(3 * p.topo->edges.size());
  const auto unknown = [](std::uint32_t c) { return static_cast<std::int64_t>(c) - 1; };
  for (std::size_t e = 0; e < p.topo->edges.size(); ++e) {
    if (!is_kite(p, e)) continue;
    const Edge& edge = p.topo->edges[e];
    const std::uint32_t c0 = p.circles->of[edge.f0], c1 = p.circles->of[edge.f1];
    const double w = kite_weight(rho[c1] - rho[c0], (*p.theta)[e]);
    const std::int64_t i = unknown(c0), j = unknown(c1);
    if (i >= 0) triplets.emplace_back(i, i, w);
    if (j >= 0) triplets.emplace_back(j, j, w);
    if (i >= 0 && j >= 0) triplets.emplace_back(std::max(i, j), std::min(i, j), -w);
  }
  const auto n = static_cast<Eigen::Index>(p.circles->count - 1);
  Eigen::SparseMatrix<double> lower(n, n);
  lower.setFromTriplets(triplets.begin(), triplets.end());
  return lower;
}

//! The largest angle-sum error over the unknown circles (all but circle 0). Circle 0's error is minus
//! their sum plus the rounding of sum theta = pi #triangles and of the kite pairs (~1e-10 on 1M
//! triangles), which no step can remove: waiting for it below tolerance only crawls; it is reported (the
//! residual) and checked against sqrt(tolerance) at the end.
double max_abs(const Eigen::VectorXd& g) {
  return g.size() > 1 ? g.tail(g.size() - 1).cwiseAbs().maxCoeff() : 0.0;
}

//! Step 2: Newton on the radii (one per circle) from the 3D circumradii, circle 0's radius held. Returns
//! the iterations.
Result<int> solve_radii(const Radii& p, std::vector<double>& rho, const CirclePatternsOptions& options,
                        RunContext& run) {
  auto state = evaluate(p, rho, run);
  if (!state) return std::unexpected(state.error());
  double error = max_abs(state->gradient);
  SparseSpdSolver solver;
  int iterations = 0, small_steps = 0;
  std::vector<double> trial(rho.size());
  while (error > options.tolerance && iterations < options.max_iterations && rho.size() > 1) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    run.progress("circle_patterns", static_cast<double>(iterations) / options.max_iterations);
    UNFOLD_RETURN_IF_ERROR(solver.refactor(hessian(p, rho)));  // analysed on the first step only
    const Eigen::VectorXd g = state->gradient.tail(state->gradient.size() - 1);
    auto step = solver.solve(-g);
    if (!step) return std::unexpected(step.error());
    if (!step->allFinite())
      return fail(Errc::unprocessable, "circle_patterns: the Newton step is not finite");
    const double predicted = g.dot(*step);
    bool accepted = false;
    double t = 1.0;
    for (int halving = 0; halving < kMaxHalvings && !accepted; ++halving, t *= 0.5) {
      trial[0] = rho[0];
      for (std::size_t f = 1; f < rho.size(); ++f)
        trial[f] = rho[f] + t * (*step)[static_cast<Eigen::Index>(f - 1)];
      auto next = evaluate(p, trial, run);
      if (!next) return std::unexpected(next.error());
      const double change = next->energy - state->energy, next_error = max_abs(next->gradient);
      const bool decreases = change <= kArmijo * t * predicted;
      const bool flat = change <= kEnergyRounding * next->magnitude && next_error < error;
      if (!std::isfinite(next->energy) || (!decreases && !flat)) continue;
      rho.swap(trial);
      *state = std::move(*next);
      error = next_error;
      accepted = true;
    }
    ++iterations;
    if (!accepted) break;
    small_steps = 2.0 * t < kSmallStep ? small_steps + 1 : 0;  // stalled: give up rather than crawl
    if (small_steps >= kMaxSmallSteps) break;
  }
  error = std::max(error, std::abs(state->gradient[0]));
  if (error > std::sqrt(options.tolerance))
    return fail(Errc::unprocessable, "circle_patterns: the radii did not converge (angle-sum error " +
                                         std::to_string(error) + ")");
  return iterations;
}

//! log of the circumradius a b c / (4 area) of a triangle with lengths l (Kahan's stable Heron for the area).
double circumradius_log(std::array<double, 3> l) {
  std::sort(l.begin(), l.end());
  const double c = l[0], b = l[1], a = l[2];
  const double sixteen_area2 = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
  return std::log(a * b * c / std::sqrt(sixteen_area2));
}

//! Every triangle's angle opposite each corner's edge (corner k -> edge k+1). Across a kite it is the kite
//! angle; on the boundary theta. Inside a circle the radii fix only the polygon's outer angles: the angles
//! at internal edges follow from the triangle sums (pi) and the internal edges (the two sides sum to theta),
//! propagated from the polygon's ears inwards. Unprocessable if an angle leaves (0, pi).
Result<std::vector<std::array<double, 3>>> opposite_angles(const Chart& work, const Topology& topo,
                                                           const std::vector<double>& theta,
                                                           const Circles& circles,
                                                           const std::vector<double>& rho) {
  const std::size_t nf = work.triangles.size();
  std::vector<std::array<double, 3>> angle(nf);
  std::vector<std::array<char, 3>> known(nf, {1, 1, 1});
  std::vector<int> unknown(nf, 0);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t e = topo.opposite[f][k];
      const Edge& edge = topo.edges[e];
      if (edge.f1 == kNone) {
        angle[f][k] = theta[e];
      } else if (circles.internal[e]) {
        known[f][k] = 0;
        ++unknown[f];
      } else {
        const std::uint32_t other = edge.f0 == f ? edge.f1 : edge.f0;
        angle[f][k] = kite_angle(rho[circles.of[other]] - rho[circles.of[f]], theta[e]);
      }
    }
  std::vector<std::uint32_t> queue;
  for (std::uint32_t f = 0; f < nf; ++f)
    if (unknown[f] == 1) queue.push_back(f);
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t f = queue[head];
    if (unknown[f] != 1) continue;
    int k = 0;
    while (known[f][k]) ++k;
    angle[f][k] = kPi;
    for (int i = 0; i < 3; ++i)
      if (i != k) angle[f][k] -= angle[f][i];
    known[f][k] = 1;
    unknown[f] = 0;
    for (int i = 0; i < 3; ++i) {  // across every internal edge of f: the other side, if still open
      const std::uint32_t e = topo.opposite[f][i];
      if (!circles.internal[e]) continue;
      const Edge& edge = topo.edges[e];
      const std::uint32_t g = edge.f0 == f ? edge.f1 : edge.f0;
      int j = 0;
      while (topo.opposite[g][j] != e) ++j;
      if (known[g][j]) continue;
      angle[g][j] = theta[e] - angle[f][i];
      known[g][j] = 1;
      if (--unknown[g] == 1) queue.push_back(g);
    }
  }
  for (std::uint32_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (!known[f][k] || !(angle[f][k] > 0.0 && angle[f][k] < kPi))
        return fail(Errc::unprocessable, "circle_patterns: triangle " + std::to_string(f) +
                                             " of a cocircular polygon has no valid angles");
  return angle;
}

//! Every vertex's angle sum in cetm's flat metric, or empty (a free boundary) when boundary_from_cetm is off
//! or cetm finds no metric on the chart's own triangles (strong noise can leave it without one, while circle
//! patterns on the intrinsic Delaunay triangulation still have a solution).
Result<std::vector<double>> cetm_boundary_sums(const Chart& chart, const CirclePatternsOptions& options,
                                               RunContext& run) {
  std::vector<double> sums;
  if (!options.boundary_from_cetm) return sums;
  auto flat = cetm_metric(chart, {.preserve_area = false}, run);
  if (!flat && flat.error().code == Errc::unprocessable) return sums;
  if (!flat) return std::unexpected(flat.error());
  sums.assign(chart.positions.size(), 0.0);
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    auto a = corner_angles({flat->lengths[f]});
    if (!a) return sums;
    for (int k = 0; k < 3; ++k) sums[chart.triangles[f][k]] += (*a)[0][k];
  }
  return sums;
}

}  // namespace

Result<ChartUv> circle_patterns(const Chart& chart, const CirclePatternsOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, "circle_patterns"));
  if (options.max_iterations < 0)
    return fail(Errc::invalid_argument, "circle_patterns: max_iterations must be >= 0");
  if (!(options.tolerance > 0.0))
    return fail(Errc::invalid_argument, "circle_patterns: tolerance must be > 0");
  if (!(options.min_angle > 0.0 && options.min_angle < 0.25 * kPi))
    return fail(Errc::invalid_argument, "circle_patterns: min_angle must be in (0, pi/4)");
  UNFOLD_RETURN_IF_ERROR(run.check());
  if (chart.triangles.size() == 1) return param_detail::place_single_triangle(chart);

  UNFOLD_RETURN_IF_ERROR(param_detail::disc_boundary_loop(chart, "circle_patterns"));
  std::vector<std::array<double, 3>> metric = edge_lengths(chart);
  auto angles = corner_angles(metric);
  if (!angles) return std::unexpected(angles.error());
  // The circles live on the triangles of `work`: the chart's own, or its intrinsic Delaunay triangulation
  // (same vertices, same metric). The UVs of its vertices are the chart's.
  Chart work;
  work.positions = chart.positions;
  work.triangles = chart.triangles;
  if (options.intrinsic_delaunay) {
    auto idt = param_detail::intrinsic_delaunay(chart.triangles, metric, run);
    if (!idt) return std::unexpected(idt.error());
    work.triangles = std::move(idt->triangles);
    metric = std::move(idt->lengths);
    angles = corner_angles(metric);
    if (!angles) return std::unexpected(angles.error());
  }
  auto boundary_sums = cetm_boundary_sums(chart, options, run);
  if (!boundary_sums) return std::unexpected(boundary_sums.error());
  auto topo = build_topology(work, *boundary_sums);
  if (!topo) return std::unexpected(topo.error());
  auto angles_out = intersection_angles(work, *topo, *angles, options.min_angle, run);
  if (!angles_out) return std::unexpected(angles_out.error());
  const std::vector<double>& theta = angles_out->theta;

  const Circles circles = merge_cocircular(work.triangles.size(), *topo, angles_out->cocircular);
  Radii p{&*topo, &theta, &circles, std::vector<double>(circles.count, 0.0)};
  for (std::uint32_t f = 0; f < work.triangles.size(); ++f) p.constant[circles.of[f]] += kPi;
  for (std::size_t e = 0; e < topo->edges.size(); ++e)
    if (!is_kite(p, e)) p.constant[circles.of[topo->edges[e].f0]] -= theta[e];
  // Initial log radii: the mean of the circle's 3D circumradii (equal when exactly cocircular).
  std::vector<double> rho(circles.count, 0.0), members(circles.count, 0.0);
  for (std::size_t f = 0; f < work.triangles.size(); ++f) {
    rho[circles.of[f]] += circumradius_log(metric[f]);
    members[circles.of[f]] += 1.0;
  }
  for (std::size_t c = 0; c < rho.size(); ++c) rho[c] /= members[c];
  auto iterations = solve_radii(p, rho, options, run);
  if (!iterations) return std::unexpected(iterations.error());

  auto triangle_angles = opposite_angles(work, *topo, theta, circles, rho);
  if (!triangle_angles) return std::unexpected(triangle_angles.error());
  // Step 3: l = 2 r sin(angle opposite), edge k = (t[k], t[k+1]).
  std::vector<std::array<double, 3>> lengths(work.triangles.size());
  double residual = 0.0;
  for (std::uint32_t f = 0; f < work.triangles.size(); ++f) {
    const std::array<double, 3>& angle = (*triangle_angles)[f];
    for (int k = 0; k < 3; ++k)
      lengths[f][(k + 1) % 3] = 2.0 * std::exp(rho[circles.of[f]]) * std::sin(angle[k]);
    residual = std::max(residual, std::abs(angle[0] + angle[1] + angle[2] - kPi));
  }
  auto uv = layout_from_lengths(work, lengths, run);
  if (!uv) return std::unexpected(uv.error());
  ChartUv out;
  out.uv = std::move(*uv);
  out.iterations = *iterations;
  out.residual = residual;
  if (options.preserve_area) param_detail::normalize_area(chart, out.uv);
  for (const Eigen::Vector2d& q : out.uv)
    if (!q.allFinite()) return fail(Errc::unprocessable, "circle_patterns: non-finite UVs");
  return out;
}

}  // namespace unfold
