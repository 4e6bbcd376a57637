#include "param/fixed_boundary.h"

#include <Eigen/SparseCore>
#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "param/chart_util.h"
#include "param/sparse_solver.h"

namespace unfold::param_detail {
namespace {

//! Relative floor of a boundary edge's length (of the mean boundary edge): keeps boundary vertices distinct.
constexpr double kMinBoundaryEdge = 1e-9;
//! Refinement steps after the first solve while the relative residual is above kTargetResidual.
constexpr int kRefinements = 2;
constexpr double kTargetResidual = 1e-14;

//! Cumulative arc length at each loop vertex (0 at loop[0]); the last entry is the total length.
std::vector<double> arc_lengths(const Chart& chart, const std::vector<VertexIndex>& loop) {
  const std::size_t nb = loop.size();
  std::vector<double> len(nb);
  double total = 0.0;
  for (std::size_t k = 0; k < nb; ++k)
    total += len[k] = (chart.positions[loop[(k + 1) % nb]] - chart.positions[loop[k]]).norm();
  const double floor = total > 0.0 ? kMinBoundaryEdge * total / static_cast<double>(nb) : 1.0;
  std::vector<double> s(nb + 1, 0.0);
  for (std::size_t k = 0; k < nb; ++k) s[k + 1] = s[k] + std::max(len[k], floor);
  return s;
}

//! A point of the square [0, 1]^2's perimeter from p in [0, 4): one unit per side, counter-clockwise.
Eigen::Vector2d square_point(int side, double f) {
  switch (side) {
    case 0:
      return {f, 0.0};
    case 1:
      return {1.0, f};
    case 2:
      return {1.0 - f, 1.0};
    default:
      return {0.0, 1.0 - f};
  }
}

std::vector<Eigen::Vector2d> place_on_square(const std::vector<double>& s, std::size_t nb) {
  std::vector<Eigen::Vector2d> uv(nb);
  if (nb < 4) {
    for (std::size_t k = 0; k < nb; ++k) uv[k] = square_point(static_cast<int>(k), 0.0);
    return uv;
  }
  const double total = s[nb];
  std::size_t corner[5] = {0, 0, 0, 0, nb};
  for (std::size_t c = 1; c < 4; ++c) {
    const double target = total * static_cast<double>(c) / 4.0;
    std::size_t best = 0;
    for (std::size_t k = 1; k < nb; ++k)
      if (std::abs(s[k] - target) < std::abs(s[best] - target)) best = k;
    corner[c] = std::clamp(best, corner[c - 1] + 1, nb - 4 + c);
  }
  for (int side = 0; side < 4; ++side) {
    const double s0 = s[corner[side]], s1 = s[corner[side + 1]];
    for (std::size_t k = corner[side]; k < corner[side + 1]; ++k)
      uv[k] = square_point(side, k == corner[side] ? 0.0 : (s[k] - s0) / (s1 - s0));
  }
  return uv;
}

//! Interior unknown index of each vertex, or -1 for boundary and unused vertices.
std::vector<std::int64_t> interior_index(const Chart& chart, const std::vector<VertexIndex>& loop,
                                         std::int64_t& count) {
  std::vector<std::int64_t> index(chart.positions.size(), -1);
  std::vector<char> on_boundary(chart.positions.size(), 0);
  for (VertexIndex v : loop) on_boundary[v] = 1;
  const std::vector<char> used = used_vertices(chart);
  count = 0;
  for (std::size_t v = 0; v < index.size(); ++v)
    if (used[v] && !on_boundary[v]) index[v] = count++;
  return index;
}

//! b - A x of the interior equations, one column per coordinate, from the weights directly.
Eigen::MatrixX2d residual(const std::vector<DirectedWeight>& weights, const std::vector<std::int64_t>& index,
                          const std::vector<Eigen::Vector2d>& uv, std::int64_t rows) {
  Eigen::MatrixX2d r = Eigen::MatrixX2d::Zero(rows, 2);
  for (const DirectedWeight& w : weights) {
    const std::int64_t i = index[w.from];
    if (i >= 0) r.row(i) += w.weight * (uv[w.to] - uv[w.from]).transpose();
  }
  return r;
}

//! Factors once, solves both coordinates, refines. Returns the relative residual.
template <class Solve>
Result<double> solve_and_refine(Solve&& solve, const std::vector<DirectedWeight>& weights,
                                const std::vector<std::int64_t>& index, const Eigen::MatrixX2d& rhs,
                                std::vector<Eigen::Vector2d>& uv, std::string_view method, RunContext& run) {
  const double rhs_norm = std::max(rhs.norm(), 1e-300);
  Eigen::MatrixX2d r = rhs;
  double relative = 1.0;
  for (int step = 0; step <= kRefinements; ++step) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    for (int c = 0; c < 2; ++c) {
      auto d = solve(Eigen::VectorXd(r.col(c)));
      if (!d) return std::unexpected(d.error());
      if (!d->allFinite())
        return fail(Errc::unprocessable, std::string(method) + ": the solve is not finite");
      for (std::size_t v = 0; v < index.size(); ++v)
        if (index[v] >= 0) uv[v][c] += (*d)[index[v]];
    }
    r = residual(weights, index, uv, rhs.rows());
    relative = r.norm() / rhs_norm;
    if (relative <= kTargetResidual) break;
  }
  return relative;
}

}  // namespace

std::vector<Eigen::Vector2d> place_on_shape(const Chart& chart, const std::vector<VertexIndex>& loop,
                                            BoundaryShape shape) {
  const std::vector<double> s = arc_lengths(chart, loop);
  const std::size_t nb = loop.size();
  if (shape == BoundaryShape::square) return place_on_square(s, nb);
  std::vector<Eigen::Vector2d> uv(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const double angle = 2.0 * std::numbers::pi * s[k] / s[nb];
    uv[k] = Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  return uv;
}

Result<ChartUv> solve_fixed_boundary(const Chart& chart, const std::vector<VertexIndex>& loop,
                                     const std::vector<Eigen::Vector2d>& boundary_uv,
                                     const std::vector<DirectedWeight>& weights, WeightSymmetry symmetry,
                                     std::string_view method, RunContext& run) {
  std::int64_t rows = 0;
  const std::vector<std::int64_t> index = interior_index(chart, loop, rows);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : boundary_uv) mean += p;
  mean /= static_cast<double>(boundary_uv.size());
  ChartUv out;
  out.uv.assign(chart.positions.size(), mean);
  for (std::size_t k = 0; k < loop.size(); ++k) out.uv[loop[k]] = boundary_uv[k];
  out.iterations = 1;
  if (rows == 0) return out;

  // Interior unknowns start at 0 so that the first residual is the right-hand side.
  for (std::size_t v = 0; v < index.size(); ++v)
    if (index[v] >= 0) out.uv[v].setZero();
  const Eigen::MatrixX2d rhs = residual(weights, index, out.uv, rows);
  std::vector<double> diagonal(static_cast<std::size_t>(rows), 0.0);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(weights.size() + static_cast<std::size_t>(rows));
  for (const DirectedWeight& w : weights) {
    const std::int64_t i = index[w.from], j = index[w.to];
    if (i < 0) continue;
    diagonal[static_cast<std::size_t>(i)] += w.weight;
    if (j >= 0 && (symmetry == WeightSymmetry::general || i > j)) triplets.emplace_back(i, j, -w.weight);
  }
  for (std::int64_t i = 0; i < rows; ++i) triplets.emplace_back(i, i, diagonal[static_cast<std::size_t>(i)]);
  Eigen::SparseMatrix<double> a(rows, rows);
  a.setFromTriplets(triplets.begin(), triplets.end());
  UNFOLD_RETURN_IF_ERROR(run.check());

  Result<double> relative = 0.0;
  if (symmetry == WeightSymmetry::symmetric) {
    SparseSpdSolver solver;
    UNFOLD_RETURN_IF_ERROR(solver.factor(a));
    relative = solve_and_refine([&](const Eigen::VectorXd& b) { return solver.solve(b); }, weights, index,
                                rhs, out.uv, method, run);
  } else {
    Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
    a.makeCompressed();
    try {
      lu.compute(a);
    } catch (const std::exception& e) {
      return fail(Errc::internal, std::string(method) + ": sparse LU failed: " + e.what());
    }
    if (lu.info() != Eigen::Success)
      return fail(Errc::unprocessable, std::string(method) + ": the interior system is singular");
    relative = solve_and_refine(
        [&](const Eigen::VectorXd& b) -> Result<Eigen::VectorXd> {
          Eigen::VectorXd x = lu.solve(b);
          if (lu.info() != Eigen::Success)
            return fail(Errc::internal, std::string(method) + ": LU solve failed");
          return x;
        },
        weights, index, rhs, out.uv, method, run);
  }
  if (!relative) return std::unexpected(relative.error());
  out.residual = *relative;
  return out;
}

Result<ChartUv> fixed_boundary_map(const Chart& chart, BoundaryShape shape, bool preserve_area,
                                   WeightSymmetry symmetry, const WeightFn& weights, std::string_view method,
                                   RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(check_chart_input(chart, method));
  UNFOLD_RETURN_IF_ERROR(run.check());
  auto loop = disc_boundary_loop(chart, method);
  if (!loop) return std::unexpected(loop.error());
  const std::vector<Eigen::Vector2d> boundary_uv = place_on_shape(chart, *loop, shape);
  auto out = solve_fixed_boundary(chart, *loop, boundary_uv, weights(chart), symmetry, method, run);
  if (!out) return out;
  if (preserve_area) normalize_area(chart, out->uv);
  for (const Eigen::Vector2d& p : out->uv)
    if (!p.allFinite()) return fail(Errc::unprocessable, std::string(method) + ": non-finite UVs");
  return out;
}

}  // namespace unfold::param_detail
