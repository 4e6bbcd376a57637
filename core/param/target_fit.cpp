#include "param/target_fit.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>

#include "param/chart_util.h"

namespace unfold {
namespace {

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

//! The end of every local/global result: area rescaling when asked for, and a check for non-finite UVs.
Result<ChartUv> finish(const Chart& chart, ChartUv out, const LocalGlobalLoop& loop) {
  if (loop.preserve_area) param_detail::normalize_area(chart, out.uv);
  for (const Eigen::Vector2d& p : out.uv)
    if (!p.allFinite()) return fail(Errc::unprocessable, std::string(loop.name) + ": non-finite UVs");
  return out;
}

}  // namespace

TargetFit::TargetFit(const Chart& chart, const std::vector<TriangleFrame>& frames)
    : chart_(chart), frames_(frames), unknowns_(number_free_vertices(chart)) {}

Status TargetFit::factor() {
  pinned_coupling_ = pinned_column(chart_, frames_, unknowns_);
  return solver_.factor(laplacian(chart_, frames_, unknowns_));
}

// Solves L x_c = sum_t area_t G_t^T (row c of L_t) for both coordinates c, as one two-column solve (one pass
// over the factor: on a 1.4M-triangle torus the hybrid's solves took most of the unfold stage).
Status TargetFit::solve(const std::vector<Eigen::Matrix2d>& targets, std::vector<Eigen::Vector2d>& uv) {
  Eigen::MatrixXd rhs(pinned_coupling_.rows(), 2);
  for (int c = 0; c < 2; ++c) {
    rhs.col(c) = -pinned_coupling_ * Eigen::VectorXd::Constant(1, uv[unknowns_.pin][c]);
    for (std::size_t f = 0; f < chart_.triangles.size(); ++f) {
      const Eigen::Vector3d g = frames_[f].area * frames_[f].grad.transpose() * targets[f].row(c).transpose();
      for (int k = 0; k < 3; ++k)
        if (const std::int64_t r = unknowns_.index[chart_.triangles[f][k]]; r >= 0) rhs(r, c) += g[k];
    }
  }
  auto x = solver_.solve_columns(rhs);
  if (!x) return std::unexpected(x.error());
  if (!x->allFinite()) return fail(Errc::unprocessable, "the local/global solve produced non-finite UVs");
  for (VertexIndex v = 0; v < uv.size(); ++v)
    if (const std::int64_t r = unknowns_.index[v]; r >= 0) uv[v] = x->row(r).transpose();
  return {};
}

Result<ChartUv> local_global(const Chart& chart, const std::vector<TriangleFrame>& frames,
                             std::vector<Eigen::Vector2d> start, const LocalStep& local,
                             const LocalGlobalLoop& loop, RunContext& run, std::vector<double>* energies,
                             std::vector<std::vector<Eigen::Vector2d>>* iterates) {
  const std::string name = loop.name;
  double area = 0.0;
  for (const TriangleFrame& f : frames) area += f.area;
  if (!(area > 0.0)) return fail(Errc::unprocessable, name + ": the chart has no area");

  ChartUv out;
  out.uv = std::move(start);
  std::vector<Eigen::Matrix2d> targets(chart.triangles.size());
  double energy = local(out.uv, targets);
  if (energies) energies->assign(1, energy / area);
  if (iterates) iterates->clear();

  TargetFit fit(chart, frames);
  if (loop.iterations > 0 && fit.has_unknowns()) {
    UNFOLD_RETURN_IF_ERROR(fit.factor());
    const std::size_t start_flips = loop.count_flips ? loop.count_flips(out.uv) : 0;
    std::vector<Eigen::Vector2d> kept;
    for (int it = 0; it < loop.iterations; ++it) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      run.progress(name, static_cast<double>(it) / loop.iterations);
      if (energy <= 1e-24 * area) break;  // already an isometry
      if (loop.count_flips) kept = out.uv;
      UNFOLD_RETURN_IF_ERROR(fit.solve(targets, out.uv));
      if (loop.count_flips && loop.count_flips(out.uv) > start_flips) {  // undo the step that flipped a triangle
        out.uv = std::move(kept);
        break;
      }
      const double before = energy;
      energy = local(out.uv, targets);
      ++out.iterations;
      if (energies) energies->push_back(energy / area);
      if (iterates) iterates->push_back(out.uv);
      if (!(before - energy > loop.tolerance * before)) break;
    }
  }
  out.residual = energy / area;
  return finish(chart, std::move(out), loop);
}

Result<ChartUv> local_global_prefix(const Chart& chart, const std::vector<Eigen::Vector2d>& start,
                                    const std::vector<double>& energies,
                                    const std::vector<std::vector<Eigen::Vector2d>>& iterates, int iterations,
                                    const LocalGlobalLoop& loop) {
  // A run stops early (converged, or a flip undone) at the same iteration whatever its limit, so a longer
  // limit than the run kept gives its last iterate.
  const std::size_t kept = std::min<std::size_t>(std::max(iterations, 0), iterates.size());
  if (energies.size() != iterates.size() + 1)
    return fail(Errc::invalid_argument, std::string(loop.name) + ": one energy per iterate and the start");
  ChartUv out;
  out.uv = kept == 0 ? start : iterates[kept - 1];
  out.iterations = static_cast<int>(kept);
  out.residual = energies[kept];
  return finish(chart, std::move(out), loop);
}

}  // namespace unfold
