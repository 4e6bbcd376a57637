#include "param/scp.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "param/chart_util.h"
#include "param/sparse_solver.h"

namespace unfold {
namespace {

//! Triangles thinner than this (twice the area over the sum of squared edge lengths) get a regularized
//! weight.
constexpr double kMinShape = 1e-8;
//! The shift sigma, relative to trace(L_C) / trace(B): large enough that L_C + sigma B factors stably, small
//! enough that the convergence rate (lambda_1 + sigma) / (lambda_2 + sigma) stays that of plain inverse
//! iteration.
constexpr double kRelativeShift = 1e-8;

//! The problem in 2m unknowns (u0, v0, u1, v1, ...) over the m used vertices.
struct Pencil {
  Eigen::SparseMatrix<double> conformal;  //!< L_C, full symmetric: x^T L_C x = 2 E_C(x)
  Eigen::VectorXd mass;                   //!< diagonal of B (boundary vertices only)
  std::vector<std::int64_t> unknown;      //!< chart vertex -> its index among the used vertices, or -1
};

//! Per triangle, the Dirichlet term (cotangent weights) minus the signed-area term, both scaled down together
//! for needle triangles so that every triangle's term stays positive semi-definite.
void add_triangle(const Chart& chart, const Triangle& t, const std::vector<std::int64_t>& unknown,
                  std::vector<Eigen::Triplet<double>>& out) {
  const Eigen::Vector3d &p0 = chart.positions[t[0]], &p1 = chart.positions[t[1]], &p2 = chart.positions[t[2]];
  const double twice_area = (p1 - p0).cross(p2 - p0).norm();
  const double size = (p1 - p0).squaredNorm() + (p2 - p1).squaredNorm() + (p0 - p2).squaredNorm();
  if (!(size > 0.0)) return;
  const double denom = std::max(twice_area, kMinShape * size);
  const double half_area = 0.5 * twice_area / denom;
  const Eigen::Vector3d* p[3] = {&p0, &p1, &p2};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& pk = *p[k];
    const double half = 0.5 * (*p[(k + 1) % 3] - pk).dot(*p[(k + 2) % 3] - pk) / denom;
    const std::int64_t ui = 2 * unknown[t[(k + 1) % 3]], uj = 2 * unknown[t[(k + 2) % 3]];
    const std::int64_t vi = ui + 1, vj = uj + 1;
    for (const auto& [a, b] : {std::pair{ui, uj}, std::pair{vi, vj}}) {
      out.emplace_back(a, a, half), out.emplace_back(b, b, half);
      out.emplace_back(a, b, -half), out.emplace_back(b, a, -half);
    }
    // Directed edge i -> j counter-clockwise: -(u_i v_j - u_j v_i) of the signed area, symmetrized.
    out.emplace_back(ui, vj, -half_area), out.emplace_back(vj, ui, -half_area);
    out.emplace_back(uj, vi, half_area), out.emplace_back(vi, uj, half_area);
  }
}

Pencil assemble(const Chart& chart, const std::vector<VertexIndex>& loop) {
  Pencil s;
  const std::vector<char> used = param_detail::used_vertices(chart);
  s.unknown.assign(chart.positions.size(), -1);
  std::int64_t m = 0;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) s.unknown[v] = m++;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(24 * chart.triangles.size());
  for (const Triangle& t : chart.triangles) add_triangle(chart, t, s.unknown, triplets);
  s.conformal.resize(2 * m, 2 * m);
  s.conformal.setFromTriplets(triplets.begin(), triplets.end());

  // Lumped boundary mass: half of each adjacent boundary edge, in units of the mean boundary edge.
  const std::size_t nb = loop.size();
  std::vector<double> len(nb);
  double total = 0.0;
  for (std::size_t k = 0; k < nb; ++k)
    total += len[k] = (chart.positions[loop[(k + 1) % nb]] - chart.positions[loop[k]]).norm();
  const double unit = total > 0.0 ? total / static_cast<double>(nb) : 1.0;
  s.mass = Eigen::VectorXd::Zero(2 * m);
  for (std::size_t k = 0; k < nb; ++k) {
    const double w = 0.5 * (len[k] + len[(k + nb - 1) % nb]) / unit;
    s.mass[2 * s.unknown[loop[k]]] = s.mass[2 * s.unknown[loop[k]] + 1] = std::max(w, 1e-9);
  }
  return s;
}

//! Removes the B-weighted mean of u and of v (the translations), then scales to x^T B x = 1. False when
//! nothing is left.
bool project_and_normalize(const Eigen::VectorXd& mass, Eigen::VectorXd& x) {
  for (int c = 0; c < 2; ++c) {
    double weighted = 0.0, weight = 0.0;
    for (Eigen::Index i = c; i < x.size(); i += 2) weighted += mass[i] * x[i], weight += mass[i];
    const double mean = weighted / weight;
    for (Eigen::Index i = c; i < x.size(); i += 2) x[i] -= mean;
  }
  const double norm = std::sqrt(x.dot(mass.cwiseProduct(x)));
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  x /= norm;
  return true;
}

//! A deterministic value in [-1, 1) from an integer (splitmix64).
double hash_unit(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / 4503599627370496.0 - 1.0;
}

//! The start vector: the chart projected onto its best-fit plane, oriented like the chart's mean normal (so
//! that it is close to the conformal map, not to its mirror image), plus a small deterministic perturbation.
Eigen::VectorXd start_vector(const Chart& chart, const Pencil& s) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (std::size_t v = 0; v < s.unknown.size(); ++v)
    if (s.unknown[v] >= 0) centroid += chart.positions[v], count += 1.0;
  centroid /= count;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t v = 0; v < s.unknown.size(); ++v)
    if (s.unknown[v] >= 0)
      cov += (chart.positions[v] - centroid) * (chart.positions[v] - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  const Eigen::Vector3d e1 = pca.eigenvectors().col(2);
  Eigen::Vector3d e2 = pca.eigenvectors().col(1);
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const Triangle& t : chart.triangles)
    normal +=
        (chart.positions[t[1]] - chart.positions[t[0]]).cross(chart.positions[t[2]] - chart.positions[t[0]]);
  if (e1.cross(e2).dot(normal) < 0.0) e2 = -e2;
  const double extent = std::sqrt(pca.eigenvalues()[2] / count);
  Eigen::VectorXd x(s.conformal.rows());
  for (std::size_t v = 0; v < s.unknown.size(); ++v) {
    const std::int64_t r = s.unknown[v];
    if (r < 0) continue;
    const Eigen::Vector3d d = chart.positions[v] - centroid;
    x[2 * r] = d.dot(e1) + 1e-6 * extent * hash_unit(2 * v);
    x[2 * r + 1] = d.dot(e2) + 1e-6 * extent * hash_unit(2 * v + 1);
  }
  return x;
}

//! Max absolute row sum.
double inf_norm(const Eigen::SparseMatrix<double>& a) {
  Eigen::VectorXd rows = Eigen::VectorXd::Zero(a.rows());
  for (Eigen::Index c = 0; c < a.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, c); it; ++it)
      rows[it.row()] += std::abs(it.value());
  return rows.maxCoeff();
}

struct Eigenpair {
  Eigen::VectorXd x;
  int iterations = 0;
  double backward_error = 1.0;
};

Result<Eigenpair> inverse_iteration(const Chart& chart, const Pencil& s, const ScpOptions& options,
                                    RunContext& run) {
  const double sigma = kRelativeShift * s.conformal.diagonal().sum() / s.mass.sum();
  Eigen::SparseMatrix<double> shifted = s.conformal;
  for (Eigen::Index i = 0; i < s.mass.size(); ++i)
    if (s.mass[i] > 0.0) shifted.coeffRef(i, i) += sigma * s.mass[i];
  const Eigen::SparseMatrix<double> lower = shifted.triangularView<Eigen::Lower>();
  SparseSpdSolver solver;
  UNFOLD_RETURN_IF_ERROR(solver.factor(lower));

  const double norm_l = inf_norm(s.conformal), norm_b = s.mass.maxCoeff();
  Eigenpair e;
  e.x = start_vector(chart, s);
  if (!project_and_normalize(s.mass, e.x)) return fail(Errc::unprocessable, "scp: the chart has no extent");
  const int max_iterations = std::max(1, options.max_iterations);
  while (e.iterations < max_iterations) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    auto y = solver.solve(s.mass.cwiseProduct(e.x));
    if (!y) return std::unexpected(y.error());
    if (!project_and_normalize(s.mass, *y)) return fail(Errc::unprocessable, "scp: the iteration collapsed");
    e.x = std::move(*y);
    ++e.iterations;
    const Eigen::VectorXd lx = s.conformal * e.x;
    const double lambda = e.x.dot(lx);  // x^T B x == 1
    const Eigen::VectorXd r = lx - lambda * s.mass.cwiseProduct(e.x);
    const double previous = e.backward_error;
    e.backward_error = r.norm() / ((norm_l + std::abs(lambda) * norm_b) * e.x.norm());
    // Below the tolerance, keep going while each step still halves the error: on large charts the spectral
    // gap is small and a tiny backward error can still hide a visible eigenvector error.
    if (e.backward_error <= options.tolerance && (e.iterations > 1 && e.backward_error > 0.5 * previous))
      break;
  }
  return e;
}

}  // namespace

Result<ChartUv> scp(const Chart& chart, const ScpOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, "scp"));
  UNFOLD_RETURN_IF_ERROR(run.check());
  auto loop = param_detail::disc_boundary_loop(chart, "scp");
  if (!loop) return std::unexpected(loop.error());
  if (chart.triangles.size() == 1) return param_detail::place_single_triangle(chart);

  const Pencil pencil = assemble(chart, *loop);
  auto pair = inverse_iteration(chart, pencil, options, run);
  if (!pair) return std::unexpected(pair.error());
  ChartUv out;
  out.iterations = pair->iterations;
  out.residual = pair->backward_error;
  out.uv.assign(chart.positions.size(), Eigen::Vector2d::Zero());  // unused vertices: the boundary centroid
  for (std::size_t v = 0; v < pencil.unknown.size(); ++v)
    if (const std::int64_t r = pencil.unknown[v]; r >= 0) out.uv[v] = {pair->x[2 * r], pair->x[2 * r + 1]};
  if (options.preserve_area) param_detail::normalize_area(chart, out.uv);
  for (const Eigen::Vector2d& p : out.uv)
    if (!p.allFinite()) return fail(Errc::unprocessable, "scp: non-finite UVs");
  return out;
}

}  // namespace unfold
