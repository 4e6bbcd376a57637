#include "param/arap.h"

#include <Eigen/SparseCore>
#include <cmath>
#include <cstdint>
#include <utility>

#include "param/chart_util.h"
#include "param/local_frames.h"
#include "param/lscm.h"
#include "param/sparse_solver.h"

namespace unfold {
namespace {

//! The rotation closest to a 2x2 matrix in the Frobenius norm: the angle maximizing trace(R^T J).
Eigen::Matrix2d closest_rotation(const Eigen::Matrix2d& j) {
  const double angle = std::atan2(j(1, 0) - j(0, 1), j(0, 0) + j(1, 1));
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

//! Lower triangle of the cotangent Laplacian sum_t area_t G_t^T G_t restricted to the free vertices.
Eigen::SparseMatrix<double> laplacian(const Chart& chart, const std::vector<TriangleFrame>& frames,
                                      const FreeVertices& unknowns) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(6 * chart.triangles.size());
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    const Eigen::Matrix3d k = frames[f].area * frames[f].grad.transpose() * frames[f].grad;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const std::int64_t r = unknowns.index[chart.triangles[f][a]],
                           c = unknowns.index[chart.triangles[f][b]];
        if (r >= 0 && c >= 0 && r >= c) triplets.emplace_back(r, c, k(a, b));
      }
  }
  Eigen::SparseMatrix<double> lower(unknowns.count, unknowns.count);
  lower.setFromTriplets(triplets.begin(), triplets.end());
  return lower;
}

//! The local step: the best rotation of every triangle; returns the energy sum_t area_t |J_t - R_t|^2.
double local_step(const Chart& chart, const std::vector<TriangleFrame>& frames,
                  const std::vector<Eigen::Vector2d>& uv, std::vector<Eigen::Matrix2d>& rotations) {
  double energy = 0.0;
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    const Eigen::Matrix2d j = jacobian(frames[f], chart.triangles[f], uv);
    rotations[f] = closest_rotation(j);
    energy += frames[f].area * (j - rotations[f]).squaredNorm();
  }
  return energy;
}

//! The global step: solves L x_c = sum_t area_t G_t^T (row c of R_t) for both coordinates c.
Status global_step(const Chart& chart, const std::vector<TriangleFrame>& frames, const FreeVertices& unknowns,
                   const Eigen::SparseMatrix<double>& pinned_coupling,
                   const std::vector<Eigen::Matrix2d>& rotations, SparseSpdSolver& solver,
                   std::vector<Eigen::Vector2d>& uv) {
  for (int c = 0; c < 2; ++c) {
    Eigen::VectorXd rhs = -pinned_coupling * Eigen::VectorXd::Constant(1, uv[unknowns.pin][c]);
    for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
      const Eigen::Vector3d g = frames[f].area * frames[f].grad.transpose() * rotations[f].row(c).transpose();
      for (int k = 0; k < 3; ++k)
        if (const std::int64_t r = unknowns.index[chart.triangles[f][k]]; r >= 0) rhs[r] += g[k];
    }
    auto x = solver.solve(rhs);
    if (!x) return std::unexpected(x.error());
    if (!x->allFinite()) return fail(Errc::unprocessable, "arap: the solve produced non-finite UVs");
    for (VertexIndex v = 0; v < uv.size(); ++v)
      if (const std::int64_t r = unknowns.index[v]; r >= 0) uv[v][c] = (*x)[r];
  }
  return {};
}

//! The Laplacian's column of the pinned vertex (as an unknowns x 1 matrix): its share of every row's rhs.
Eigen::SparseMatrix<double> pinned_column(const Chart& chart, const std::vector<TriangleFrame>& frames,
                                          const FreeVertices& unknowns) {
  std::vector<Eigen::Triplet<double>> triplets;
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    for (int b = 0; b < 3; ++b) {
      if (chart.triangles[f][b] != unknowns.pin) continue;
      const Eigen::Vector3d k = frames[f].area * frames[f].grad.transpose() * frames[f].grad.col(b);
      for (int a = 0; a < 3; ++a)
        if (const std::int64_t r = unknowns.index[chart.triangles[f][a]]; r >= 0)
          triplets.emplace_back(r, 0, k[a]);
    }
  Eigen::SparseMatrix<double> column(unknowns.count, 1);
  column.setFromTriplets(triplets.begin(), triplets.end());
  return column;
}

}  // namespace

Result<ChartUv> arap_from(const Chart& chart, std::vector<Eigen::Vector2d> start, const ArapOptions& options,
                          RunContext& run, std::vector<double>* energies) {
  UNFOLD_RETURN_IF_ERROR(check_chart_and_uv(chart, start, "arap"));
  if (options.iterations < 0) return fail(Errc::invalid_argument, "arap: iterations must be >= 0");
  if (!(options.tolerance >= 0.0)) return fail(Errc::invalid_argument, "arap: tolerance must be >= 0");
  UNFOLD_RETURN_IF_ERROR(run.check());

  const std::vector<TriangleFrame> frames = triangle_frames(chart);
  double area = 0.0;
  for (const TriangleFrame& f : frames) area += f.area;
  if (!(area > 0.0)) return fail(Errc::unprocessable, "arap: the chart has no area");
  const FreeVertices unknowns = number_free_vertices(chart);

  ChartUv out;
  out.uv = std::move(start);
  std::vector<Eigen::Matrix2d> rotations(chart.triangles.size());
  double energy = local_step(chart, frames, out.uv, rotations);
  if (energies) energies->assign(1, energy / area);

  if (options.iterations > 0 && unknowns.count > 0) {
    SparseSpdSolver solver;
    UNFOLD_RETURN_IF_ERROR(solver.factor(laplacian(chart, frames, unknowns)));
    const Eigen::SparseMatrix<double> coupling = pinned_column(chart, frames, unknowns);
    for (int it = 0; it < options.iterations; ++it) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      run.progress("arap", static_cast<double>(it) / options.iterations);
      if (energy <= 1e-24 * area) break;  // already an isometry
      UNFOLD_RETURN_IF_ERROR(global_step(chart, frames, unknowns, coupling, rotations, solver, out.uv));
      const double before = energy;
      energy = local_step(chart, frames, out.uv, rotations);
      ++out.iterations;
      if (energies) energies->push_back(energy / area);
      if (!(before - energy > options.tolerance * before)) break;
    }
  }
  out.residual = energy / area;
  if (options.preserve_area) param_detail::normalize_area(chart, out.uv);
  for (const Eigen::Vector2d& p : out.uv)
    if (!p.allFinite()) return fail(Errc::unprocessable, "arap: non-finite UVs");
  return out;
}

Result<ChartUv> arap(const Chart& chart, const ArapOptions& options, RunContext& run) {
  auto start = lscm(chart, LscmOptions{.preserve_area = true}, run);
  if (!start) return std::unexpected(start.error());
  return arap_from(chart, std::move(start->uv), options, run);
}

}  // namespace unfold
