#include "param/bff.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>

#include "param/bff_curve.h"
#include "param/chart_util.h"
#include "param/fixed_boundary.h"
#include "param/sparse_solver.h"

namespace unfold {
namespace {

using Vec = Eigen::VectorXd;
using SpMat = Eigen::SparseMatrix<double>;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
//! Triangles thinner than this (twice the area over the sum of squared edge lengths) get a regularized
//! cotangent weight, as in lscm and harmonic.
constexpr double kMinShape = 1e-8;
//! Relative floor of a boundary edge's length (of the mean boundary edge): keeps boundary vertices distinct.
constexpr double kMinBoundaryEdge = 1e-9;
//! Rectangle corners: curvatures within this of a window's sharpest count as equally sharp (radians).
constexpr double kCornerSlack = std::numbers::pi / 8.0;
//! Prescribed exterior angles must sum to 2 pi within this.
constexpr double kAngleSumTolerance = 1e-6;
//! Disk boundary: at most this many Neumann-to-Dirichlet solves, fewer once the angles change by less than
//! kDiskTolerance (radians) from one to the next, or by more than kDiskStall times the previous change.
constexpr int kDiskIterations = 16;
constexpr double kDiskTolerance = 1e-9;
constexpr double kDiskStall = 0.9;
//! Iterative refinement of each solve while its relative residual is above kTargetResidual.
constexpr int kRefinements = 2;
constexpr double kTargetResidual = 1e-14;

//! The cotangent Laplacian of a disc chart with its unknowns numbered interior first, then the boundary loop,
//! the curvatures in the same order, and the factorizations built from it (each once, on demand).
struct Problem {
  std::vector<VertexIndex> loop;  //!< boundary loop, chart on the left, from the smallest vertex index
  std::vector<std::int64_t> row;  //!< chart vertex -> unknown, -1 when used by no triangle
  std::int64_t interior = 0;      //!< rows [0, interior) are interior vertices, the loop follows
  SpMat laplacian;                //!< full, symmetric positive semi-definite: (L u)_i = sum w_ij (u_i - u_j)
  SpMat l_ii, l_ib, l_bi, l_bb;   //!< its blocks
  Vec curvature;                  //!< angle defect 2 pi - sum(theta) inside, pi - sum(theta) on the boundary
  std::vector<double> lengths;    //!< 3D length of boundary edge k (loop[k] -> loop[k+1]), floored
  std::unique_ptr<SparseSpdSolver> dirichlet;  //!< factorization of L_II
  std::unique_ptr<SparseSpdSolver> neumann;    //!< of L without its last row and column (one vertex pinned)
  SpMat pinned;                                //!< that matrix
  double residual = 0.0;                       //!< the largest relative residual of the solves so far
  int boundary_solves = 0;                     //!< solves of the boundary problem (DtN or NtD)
};

std::size_t boundary_size(const Problem& p) { return p.loop.size(); }

void number_vertices(const Chart& chart, Problem& p) {
  const std::vector<char> used = param_detail::used_vertices(chart);
  std::vector<char> on_boundary(chart.positions.size(), 0);
  for (const VertexIndex v : p.loop) on_boundary[v] = 1;
  p.row.assign(chart.positions.size(), -1);
  p.interior = 0;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v] && !on_boundary[v]) p.row[v] = p.interior++;
  for (std::size_t k = 0; k < p.loop.size(); ++k)
    p.row[p.loop[k]] = p.interior + static_cast<std::int64_t>(k);
}

//! The cotangent Laplacian and the angle sums from one pass over the triangles.
void assemble(const Chart& chart, Problem& p) {
  const std::int64_t n = p.interior + static_cast<std::int64_t>(boundary_size(p));
  Vec diagonal = Vec::Zero(n), angle_sum = Vec::Zero(n);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(6 * chart.triangles.size() + static_cast<std::size_t>(n));
  for (const Triangle& t : chart.triangles) {
    const Eigen::Vector3d* q[3] = {&chart.positions[t[0]], &chart.positions[t[1]], &chart.positions[t[2]]};
    const double twice_area = (*q[1] - *q[0]).cross(*q[2] - *q[0]).norm();
    const double size =
        (*q[1] - *q[0]).squaredNorm() + (*q[2] - *q[1]).squaredNorm() + (*q[0] - *q[2]).squaredNorm();
    const double denom = std::max(twice_area, kMinShape * size);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = *q[(k + 1) % 3] - *q[k], b = *q[(k + 2) % 3] - *q[k];
      const std::int64_t rk = p.row[t[k]], ri = p.row[t[(k + 1) % 3]], rj = p.row[t[(k + 2) % 3]];
      angle_sum[rk] += std::atan2(a.cross(b).norm(), a.dot(b));
      if (!(size > 0.0)) continue;  // all corners coincide: no weight
      const double half_cot = 0.5 * a.dot(b) / denom;
      diagonal[ri] += half_cot;
      diagonal[rj] += half_cot;
      triplets.emplace_back(ri, rj, -half_cot);
      triplets.emplace_back(rj, ri, -half_cot);
    }
  }
  for (std::int64_t r = 0; r < n; ++r) triplets.emplace_back(r, r, diagonal[r]);
  p.laplacian.resize(n, n);
  p.laplacian.setFromTriplets(triplets.begin(), triplets.end());
  p.curvature.resize(n);
  for (std::int64_t r = 0; r < n; ++r)
    p.curvature[r] = (r < p.interior ? kTwoPi : std::numbers::pi) - angle_sum[r];

  const std::int64_t ni = p.interior, nb = n - ni;
  p.l_ii = p.laplacian.topLeftCorner(ni, ni);
  p.l_ib = p.laplacian.topRightCorner(ni, nb);
  p.l_bi = p.laplacian.bottomLeftCorner(nb, ni);
  p.l_bb = p.laplacian.bottomRightCorner(nb, nb);
}

void boundary_lengths(const Chart& chart, Problem& p) {
  const std::size_t nb = boundary_size(p);
  p.lengths.resize(nb);
  double total = 0.0;
  for (std::size_t k = 0; k < nb; ++k)
    total += p.lengths[k] = (chart.positions[p.loop[(k + 1) % nb]] - chart.positions[p.loop[k]]).norm();
  const double floor = total > 0.0 ? kMinBoundaryEdge * total / static_cast<double>(nb) : 1.0;
  for (double& l : p.lengths) l = std::max(l, floor);
}

//! Everything but the factorizations: input checks, the loop, the numbering, L and the curvatures.
Result<Problem> setup(const Chart& chart, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, "bff"));
  UNFOLD_RETURN_IF_ERROR(run.check());
  auto loop = param_detail::disc_boundary_loop(chart, "bff");
  if (!loop) return std::unexpected(loop.error());
  Problem p;
  p.loop = std::move(*loop);
  number_vertices(chart, p);
  assemble(chart, p);
  boundary_lengths(chart, p);
  UNFOLD_RETURN_IF_ERROR(run.check());
  return p;
}

//! x with A x = b from a factorization of A, refined while the residual shrinks; records the residual.
Result<Vec> refined_solve(SparseSpdSolver& solver, const SpMat& a, const Vec& b, Problem& p,
                          RunContext& run) {
  const double b_norm = b.norm();
  if (!(b_norm > 0.0)) return Vec(Vec::Zero(b.size()));
  auto x = solver.solve(b);
  if (!x) return x;
  double relative = 0.0;
  for (int step = 0;; ++step) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    if (!x->allFinite()) return fail(Errc::unprocessable, "bff: the solve produced non-finite values");
    const Vec r = b - a * *x;
    relative = r.norm() / b_norm;
    if (relative <= kTargetResidual || step == kRefinements) break;
    auto d = solver.solve(r);
    if (!d) return d;
    *x += *d;
  }
  p.residual = std::max(p.residual, relative);
  return x;
}

Status factor(std::unique_ptr<SparseSpdSolver>& solver, const SpMat& full, RunContext& run) {
  if (solver) return {};
  UNFOLD_RETURN_IF_ERROR(run.check());
  auto s = std::make_unique<SparseSpdSolver>();
  const SpMat lower = full.triangularView<Eigen::Lower>();
  UNFOLD_RETURN_IF_ERROR(s->factor(lower));
  solver = std::move(s);
  return {};
}

//! u_I of the metric e^{2u} with target interior angle defects `target` (zero: flat) and boundary values u_B:
//! L_II u_I = target - Omega_I - L_IB u_B.
Result<Vec> interior_scale(Problem& p, const Vec& target, const Vec& u_b, RunContext& run) {
  if (p.interior == 0) return Vec();
  UNFOLD_RETURN_IF_ERROR(factor(p.dirichlet, p.l_ii, run));
  const Vec rhs = target - p.curvature.head(p.interior) - p.l_ib * u_b;
  return refined_solve(*p.dirichlet, p.l_ii, rhs, p, run);
}

//! Dirichlet to Neumann: the exterior angles k~ = k + (L u)_B of the flat metric with boundary scale u_B.
Result<Vec> angles_from_scale(Problem& p, const Vec& u_b, RunContext& run) {
  auto u_i = interior_scale(p, Vec::Zero(p.interior), u_b, run);
  if (!u_i) return u_i;
  ++p.boundary_solves;
  Vec k = p.curvature.tail(static_cast<std::int64_t>(boundary_size(p))) + p.l_bb * u_b;
  if (p.interior > 0) k += p.l_bi * *u_i;
  return k;
}

//! Neumann to Dirichlet: the boundary scale u_B of the flat metric whose boundary turns by k~ (summing to
//! 2 pi): L u = (-Omega_I, k~ - k), one vertex pinned, u then shifted so that the length-weighted mean of u
//! over the boundary edges is 0 (the boundary keeps its total length to first order).
Result<Vec> scale_from_angles(Problem& p, const Vec& angles, RunContext& run) {
  const std::int64_t n = p.laplacian.rows(), nb = static_cast<std::int64_t>(boundary_size(p));
  if (!p.neumann) p.pinned = p.laplacian.topLeftCorner(n - 1, n - 1);
  UNFOLD_RETURN_IF_ERROR(factor(p.neumann, p.pinned, run));
  Vec rhs(n);
  rhs.head(p.interior) = -p.curvature.head(p.interior);
  rhs.tail(nb) = angles - p.curvature.tail(nb);
  auto u = refined_solve(*p.neumann, p.pinned, Vec(rhs.head(n - 1)), p, run);
  if (!u) return u;
  ++p.boundary_solves;
  Vec u_b(nb);
  u_b.head(nb - 1) = u->tail(nb - 1);
  u_b[nb - 1] = 0.0;
  double weighted = 0.0, total = 0.0;
  for (std::int64_t k = 0; k < nb; ++k) {
    const double l = p.lengths[static_cast<std::size_t>(k)];
    weighted += l * 0.5 * (u_b[k] + u_b[(k + 1) % nb]);
    total += l;
  }
  u_b.array() -= weighted / total;
  return u_b;
}

std::vector<double> scaled_lengths(const Problem& p, const Vec& u_b) {
  const std::size_t nb = boundary_size(p);
  std::vector<double> out(nb);
  for (std::size_t k = 0; k < nb; ++k)
    out[k] =
        std::exp(0.5 * (u_b[static_cast<std::int64_t>(k)] + u_b[static_cast<std::int64_t>((k + 1) % nb)])) *
        p.lengths[k];
  return out;
}

//! The boundary polygon from exterior angles and scale factors (lengths closed by the paper's adjustment).
Result<std::vector<Eigen::Vector2d>> curve(const Problem& p, const Vec& angles, const Vec& u_b) {
  const std::vector<double> k(angles.data(), angles.data() + angles.size());
  return param_detail::closed_curve(k, scaled_lengths(p, u_b), p.lengths);
}

//! Disk: the angles of the polygon inscribed in a circle with the current lengths, then the scale factors of
//! those angles, until the angles change by less than kDiskTolerance or stop shrinking their change (the
//! maps of a disc onto a disk form a family, its Moebius transformations: once the iteration only drifts
//! along it, every further step is as circular and as consistent as the last); the last lengths inscribed.
Result<std::vector<Eigen::Vector2d>> disk_curve(Problem& p, RunContext& run) {
  const auto nb = static_cast<std::int64_t>(boundary_size(p));
  Vec u_b = Vec::Zero(nb), last;
  double last_change = INFINITY;
  for (int it = 0; it < kDiskIterations; ++it) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    const std::vector<double> turn = param_detail::inscribed_exterior_angles(scaled_lengths(p, u_b));
    const Vec angles = Eigen::Map<const Vec>(turn.data(), nb);
    if (it > 0) {
      const double change = (angles - last).cwiseAbs().maxCoeff();
      if (change < kDiskTolerance || change > kDiskStall * last_change) break;
      last_change = change;
    }
    auto u = scale_from_angles(p, angles, run);
    if (!u) return std::unexpected(u.error());
    u_b = *u;
    last = angles;
  }
  return param_detail::inscribed_polygon(scaled_lengths(p, u_b));
}

//! Rectangle corners: the loop is split into four windows, each a quarter of its 3D length centred on a
//! quarter point (measured from loop[0], the smallest vertex index). In each window the corner is the vertex
//! nearest the quarter point among those whose geodesic curvature k is within kCornerSlack of the window's
//! largest: a chart with corners of its own keeps them (a planar rectangle maps to itself), a smooth boundary
//! gets its corners at the quarter points. A window without a vertex falls back to tutte's square rule.
std::vector<std::size_t> rectangle_corners(const Chart& chart, const Problem& p) {
  const std::size_t nb = boundary_size(p);
  std::vector<double> s(nb + 1, 0.0);
  for (std::size_t k = 0; k < nb; ++k) s[k + 1] = s[k] + p.lengths[k];
  const double quarter = 0.25 * s[nb];
  double best_k[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
  auto window = [&](std::size_t k) { return static_cast<int>(std::floor(s[k] / quarter + 0.5)) % 4; };
  for (std::size_t k = 0; k < nb; ++k)
    best_k[window(k)] = std::max(best_k[window(k)], p.curvature[p.interior + static_cast<std::int64_t>(k)]);
  std::vector<std::size_t> corner(4, nb);
  double best_distance[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  for (std::size_t k = 0; k < nb; ++k) {
    const int w = window(k);
    if (p.curvature[p.interior + static_cast<std::int64_t>(k)] < best_k[w] - kCornerSlack) continue;
    const double distance = w == 0 ? std::min(s[k], s[nb] - s[k]) : std::abs(s[k] - w * quarter);
    if (distance < best_distance[w]) best_distance[w] = distance, corner[w] = k;
  }
  if (std::find(corner.begin(), corner.end(), nb) == corner.end()) return corner;
  const std::vector<Eigen::Vector2d> square =
      param_detail::place_on_shape(chart, p.loop, BoundaryShape::square);
  corner.clear();
  for (std::size_t k = 0; k < nb; ++k)
    if ((square[k].x() == 0.0 || square[k].x() == 1.0) && (square[k].y() == 0.0 || square[k].y() == 1.0))
      corner.push_back(k);
  return corner;
}

//! Rectangle: pi/2 at the four corners, 0 elsewhere.
Vec rectangle_angles(const Chart& chart, const Problem& p) {
  Vec angles = Vec::Zero(static_cast<std::int64_t>(boundary_size(p)));
  for (const std::size_t k : rectangle_corners(chart, p))
    angles[static_cast<std::int64_t>(k)] = 0.5 * std::numbers::pi;
  return angles;
}

//! The interior as the harmonic extension of both coordinates of the boundary polygon.
Result<ChartUv> extend(const Chart& chart, Problem& p, const std::vector<Eigen::Vector2d>& boundary,
                       bool preserve_area, RunContext& run) {
  const auto nb = static_cast<std::int64_t>(boundary_size(p));
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& q : boundary) centroid += q;
  centroid /= static_cast<double>(nb);
  ChartUv out;
  out.uv.assign(chart.positions.size(), centroid);
  for (std::size_t k = 0; k < p.loop.size(); ++k) out.uv[p.loop[k]] = boundary[k];
  if (p.interior > 0) {
    UNFOLD_RETURN_IF_ERROR(factor(p.dirichlet, p.l_ii, run));
    for (int c = 0; c < 2; ++c) {
      Vec x_b(nb);
      for (std::int64_t k = 0; k < nb; ++k) x_b[k] = boundary[static_cast<std::size_t>(k)][c];
      auto x = refined_solve(*p.dirichlet, p.l_ii, Vec(-(p.l_ib * x_b)), p, run);
      if (!x) return std::unexpected(x.error());
      for (std::size_t v = 0; v < p.row.size(); ++v)
        if (p.row[v] >= 0 && p.row[v] < p.interior) out.uv[v][c] = (*x)[p.row[v]];
    }
  }
  if (preserve_area) param_detail::normalize_area(chart, out.uv);
  for (const Eigen::Vector2d& q : out.uv)
    if (!q.allFinite()) return fail(Errc::unprocessable, "bff: non-finite UVs");
  out.iterations = std::max(1, p.boundary_solves);
  out.residual = p.residual;
  return out;
}

Result<ChartUv> from_angles(const Chart& chart, Problem& p, const Vec& angles, bool preserve_area,
                            RunContext& run) {
  auto u_b = scale_from_angles(p, angles, run);
  if (!u_b) return std::unexpected(u_b.error());
  auto boundary = curve(p, angles, *u_b);
  if (!boundary) return std::unexpected(boundary.error());
  return extend(chart, p, *boundary, preserve_area, run);
}

Result<ChartUv> from_scale(const Chart& chart, Problem& p, const Vec& u_b, bool preserve_area,
                           RunContext& run) {
  auto angles = angles_from_scale(p, u_b, run);
  if (!angles) return std::unexpected(angles.error());
  auto boundary = curve(p, *angles, u_b);
  if (!boundary) return std::unexpected(boundary.error());
  return extend(chart, p, *boundary, preserve_area, run);
}

}  // namespace

Result<ChartUv> bff(const Chart& chart, const BffOptions& options, RunContext& run) {
  auto p = setup(chart, run);
  if (!p) return std::unexpected(p.error());
  const auto nb = static_cast<std::int64_t>(boundary_size(*p));
  BffBoundary shape = options.boundary;
  if (shape == BffBoundary::rectangle && nb < 4) shape = BffBoundary::disk;
  switch (shape) {
    case BffBoundary::free:
      return from_scale(chart, *p, Vec::Zero(nb), options.preserve_area, run);
    case BffBoundary::rectangle:
      return from_angles(chart, *p, rectangle_angles(chart, *p), options.preserve_area, run);
    case BffBoundary::disk: {
      auto boundary = disk_curve(*p, run);
      if (!boundary) return std::unexpected(boundary.error());
      return extend(chart, *p, *boundary, options.preserve_area, run);
    }
  }
  return fail(Errc::invalid_argument, "bff: unknown boundary shape");
}

Result<ChartUv> bff_with_boundary(const Chart& chart, const BffBoundaryData& data, bool preserve_area,
                                  RunContext& run) {
  if (data.values.size() != chart.positions.size())
    return fail(Errc::invalid_argument, "bff: boundary data needs one value per chart vertex");
  auto p = setup(chart, run);
  if (!p) return std::unexpected(p.error());
  const auto nb = static_cast<std::int64_t>(boundary_size(*p));
  Vec values(nb);
  for (std::int64_t k = 0; k < nb; ++k) {
    values[k] = data.values[p->loop[static_cast<std::size_t>(k)]];
    if (!std::isfinite(values[k])) return fail(Errc::invalid_argument, "bff: a boundary value is not finite");
  }
  if (data.kind == BffData::scale_factors) return from_scale(chart, *p, values, preserve_area, run);
  if (!(std::abs(values.sum() - kTwoPi) <= kAngleSumTolerance))
    return fail(Errc::invalid_argument,
                "bff: the exterior angles sum to " + std::to_string(values.sum()) + ", not 2 pi");
  values.array() -= (values.sum() - kTwoPi) / static_cast<double>(nb);  // exactly 2 pi: the curve closes
  return from_angles(chart, *p, values, preserve_area, run);
}

Result<std::vector<double>> bff_cone_scale_factors(const Chart& chart, const std::vector<BffCone>& cones,
                                                   const std::vector<double>& boundary_u, RunContext& run) {
  if (!boundary_u.empty() && boundary_u.size() != chart.positions.size())
    return fail(Errc::invalid_argument, "bff: boundary scale factors need one value per chart vertex");
  auto p = setup(chart, run);
  if (!p) return std::unexpected(p.error());
  Vec target = Vec::Zero(p->interior);
  for (const BffCone& cone : cones) {
    if (cone.vertex >= chart.positions.size() || p->row[cone.vertex] < 0 ||
        p->row[cone.vertex] >= p->interior)
      return fail(Errc::invalid_argument, "bff: a cone is not an interior vertex of the chart");
    if (!std::isfinite(cone.angle_defect) || !(cone.angle_defect < kTwoPi))
      return fail(Errc::invalid_argument, "bff: a cone's angle defect must be finite and below 2 pi");
    target[p->row[cone.vertex]] += cone.angle_defect;
  }
  const auto nb = static_cast<std::int64_t>(boundary_size(*p));
  Vec u_b = Vec::Zero(nb);
  for (std::int64_t k = 0; k < nb && !boundary_u.empty(); ++k) {
    u_b[k] = boundary_u[p->loop[static_cast<std::size_t>(k)]];
    if (!std::isfinite(u_b[k])) return fail(Errc::invalid_argument, "bff: a boundary value is not finite");
  }
  auto u_i = interior_scale(*p, target, u_b, run);
  if (!u_i) return std::unexpected(u_i.error());
  std::vector<double> u(chart.positions.size(), 0.0);
  for (std::size_t v = 0; v < u.size(); ++v) {
    const std::int64_t r = p->row[v];
    if (r >= 0) u[v] = r < p->interior ? (*u_i)[r] : u_b[r - p->interior];
  }
  return u;
}

}  // namespace unfold
