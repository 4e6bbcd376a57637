#include "param/cetm.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "param/chart_util.h"
#include "param/clausen.h"
#include "param/layout_from_lengths.h"
#include "param/sparse_solver.h"

namespace unfold {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kMaxHalvings = 40;           //!< line-search halvings before a step is given up
constexpr double kSmallStep = 1.0 / 1024;  //!< an accepted step below this fraction of Newton's is small
constexpr int kMaxSmallSteps = 4;          //!< this many small steps in a row: stalled, give up
constexpr double kArmijo = 1e-4;           //!< sufficient decrease, as a fraction of the predicted decrease
constexpr double kEnergyRounding =
    1e-13;  //!< energy changes below this (relative to its magnitude) are noise
constexpr std::size_t kCheckEvery = 1 << 15;  //!< triangles between two polls of run.check()

//! Angles and cotangents of one triangle from its edge lengths; corner k faces edge (k+1) % 3.
struct TriangleAngles {
  bool valid = false;  //!< the lengths satisfy the triangle inequality strictly
  std::array<double, 3> angle{}, cot{};
};

TriangleAngles triangle_angles(const std::array<double, 3>& l) {
  TriangleAngles out;
  const double s = 0.5 * (l[0] + l[1] + l[2]);
  const std::array<double, 3> gap = {s - l[0], s - l[1], s - l[2]};  // half the triangle-inequality slacks
  if (!(gap[0] > 0.0 && gap[1] > 0.0 && gap[2] > 0.0)) return out;
  const double twice_area = 2.0 * std::sqrt(s * gap[0] * gap[1] * gap[2]);
  if (!(twice_area > 0.0) || !std::isfinite(twice_area)) return out;
  for (int k = 0; k < 3; ++k) {
    const int opposite = (k + 1) % 3, b = k, c = (k + 2) % 3;
    // tan(angle / 2) = sqrt((s - b)(s - c) / (s (s - a))): accurate for needles and near-flat corners alike.
    out.angle[k] = 2.0 * std::atan2(std::sqrt(gap[b] * gap[c]), std::sqrt(s * gap[opposite]));
    out.cot[k] = (l[b] * l[b] + l[c] * l[c] - l[opposite] * l[opposite]) / (2.0 * twice_area);
  }
  out.valid = true;
  return out;
}

//! The problem's fixed data: the 3D log lengths, which vertices are free, and their numbering.
struct Problem {
  const Chart* chart = nullptr;
  std::vector<std::array<double, 3>> log_length;  //!< per triangle, log of edge (t[k], t[k+1]) in 3D
  std::vector<std::int64_t> free_index;           //!< interior vertex -> unknown, else -1
  std::int64_t unknowns = 0;
};

std::array<double, 3> scaled_lengths(const Problem& p, const std::vector<double>& u, std::uint32_t f) {
  const Triangle& t = p.chart->triangles[f];
  std::array<double, 3> l{};
  for (int k = 0; k < 3; ++k) l[k] = std::exp(p.log_length[f][k] + 0.5 * (u[t[k]] + u[t[(k + 1) % 3]]));
  return l;
}

//! The energy at u, its magnitude (for telling a real decrease from rounding) and the angle sums per vertex.
struct State {
  bool valid = false;
  double energy = 0.0, magnitude = 0.0;
  std::vector<double> angle_sum;
};

//! E(u) = sum_t [2 f_t - pi (u_i + u_j + u_k)] + sum_i 2pi u_i over interior i, with
//! f_t = sum_k angle_k log(l_opposite k) + Lobachevsky(angle_k): dE/du_i = 2pi - (angle sum at i).
Result<State> evaluate(const Problem& p, const std::vector<double>& u, RunContext& run) {
  const Chart& chart = *p.chart;
  State s;
  s.angle_sum.assign(chart.positions.size(), 0.0);
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f) {
    if (f % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const Triangle& t = chart.triangles[f];
    const std::array<double, 3> l = scaled_lengths(p, u, f);
    const TriangleAngles a = triangle_angles(l);
    if (!a.valid) return s;
    for (int k = 0; k < 3; ++k) {
      const double log_opposite =
          p.log_length[f][(k + 1) % 3] + 0.5 * (u[t[(k + 1) % 3]] + u[t[(k + 2) % 3]]);
      const double term =
          2.0 * (a.angle[k] * log_opposite + param_detail::lobachevsky(a.angle[k])) - kPi * u[t[k]];
      s.energy += term;
      s.magnitude += std::abs(term);
      s.angle_sum[t[k]] += a.angle[k];
    }
  }
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    if (p.free_index[v] >= 0) {
      s.energy += 2.0 * kPi * u[v];
      s.magnitude += std::abs(2.0 * kPi * u[v]);
    }
  s.valid = true;
  return s;
}

//! The gradient at the free vertices, 2pi - angle sum, and its max norm.
Eigen::VectorXd gradient(const Problem& p, const State& s, double& max_error) {
  Eigen::VectorXd g(p.unknowns);
  max_error = 0.0;
  for (std::size_t v = 0; v < p.free_index.size(); ++v)
    if (p.free_index[v] >= 0) {
      g[p.free_index[v]] = 2.0 * kPi - s.angle_sum[v];
      max_error = std::max(max_error, std::abs(g[p.free_index[v]]));
    }
  return g;
}

//! Lower triangle of the cotangent Laplacian of the metric at u, restricted to the free vertices.
Eigen::SparseMatrix<double> hessian(const Problem& p, const std::vector<double>& u) {
  const Chart& chart = *p.chart;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(9 * chart.triangles.size());
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f) {
    const Triangle& t = chart.triangles[f];
    const TriangleAngles a = triangle_angles(scaled_lengths(p, u, f));
    for (int k = 0; k < 3; ++k) {
      const double w = 0.5 * a.cot[k];
      const std::int64_t i = p.free_index[t[(k + 1) % 3]], j = p.free_index[t[(k + 2) % 3]];
      if (i >= 0) triplets.emplace_back(i, i, w);
      if (j >= 0) triplets.emplace_back(j, j, w);
      if (i >= 0 && j >= 0) triplets.emplace_back(std::max(i, j), std::min(i, j), -w);
    }
  }
  Eigen::SparseMatrix<double> lower(p.unknowns, p.unknowns);
  lower.setFromTriplets(triplets.begin(), triplets.end());
  return lower;
}

Result<Problem> make_problem(const Chart& chart) {
  auto loop = param_detail::disc_boundary_loop(chart, "cetm");
  if (!loop) return std::unexpected(loop.error());
  Problem p;
  p.chart = &chart;
  p.log_length.resize(chart.triangles.size());
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f) {
    const Triangle& t = chart.triangles[f];
    std::array<double, 3> l{};
    for (int k = 0; k < 3; ++k) l[k] = (chart.positions[t[(k + 1) % 3]] - chart.positions[t[k]]).norm();
    if (!triangle_angles(l).valid)
      return fail(Errc::unprocessable, "cetm: triangle " + std::to_string(f) + " is degenerate in 3D");
    for (int k = 0; k < 3; ++k) p.log_length[f][k] = std::log(l[k]);
  }
  std::vector<char> interior = param_detail::used_vertices(chart);
  for (VertexIndex v : *loop) interior[v] = 0;
  p.free_index.assign(chart.positions.size(), -1);
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    if (interior[v]) p.free_index[v] = p.unknowns++;
  return p;
}

}  // namespace

Result<CetmMetric> cetm_metric(const Chart& chart, const CetmOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, "cetm"));
  if (options.max_iterations < 0) return fail(Errc::invalid_argument, "cetm: max_iterations must be >= 0");
  if (!(options.tolerance > 0.0)) return fail(Errc::invalid_argument, "cetm: tolerance must be > 0");
  UNFOLD_RETURN_IF_ERROR(run.check());
  auto problem = make_problem(chart);
  if (!problem) return std::unexpected(problem.error());
  const Problem& p = *problem;

  CetmMetric out;
  out.u.assign(chart.positions.size(), 0.0);
  auto state = evaluate(p, out.u, run);
  if (!state) return std::unexpected(state.error());
  double max_error = 0.0;
  Eigen::VectorXd g = gradient(p, *state, max_error);
  SparseSpdSolver solver;
  int small_steps = 0;
  while (p.unknowns > 0 && max_error > options.tolerance && out.iterations < options.max_iterations) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    run.progress("cetm", static_cast<double>(out.iterations) / options.max_iterations);
    UNFOLD_RETURN_IF_ERROR(solver.factor(hessian(p, out.u)));
    auto step = solver.solve(-g);
    if (!step) return std::unexpected(step.error());
    if (!step->allFinite()) return fail(Errc::unprocessable, "cetm: the Newton step is not finite");
    const double predicted = g.dot(*step);  // directional derivative, negative for a descent direction
    bool accepted = false;
    std::vector<double> trial(out.u.size());
    double t = 1.0;
    for (int halving = 0; halving < kMaxHalvings && !accepted; ++halving, t *= 0.5) {
      for (std::size_t v = 0; v < trial.size(); ++v)
        trial[v] = p.free_index[v] >= 0 ? out.u[v] + t * (*step)[p.free_index[v]] : out.u[v];
      auto next = evaluate(p, trial, run);
      if (!next) return std::unexpected(next.error());
      if (!next->valid) continue;  // a triangle inequality fails: shorter step
      const double change = next->energy - state->energy;
      double next_error = 0.0;
      Eigen::VectorXd next_g = gradient(p, *next, next_error);
      const bool decreases = change <= kArmijo * t * predicted;
      // Near the minimum the energy's change drowns in its rounding: then the angle error must shrink.
      const bool flat = change <= kEnergyRounding * next->magnitude && next_error < max_error;
      if (!decreases && !flat) continue;
      out.u.swap(trial);
      *state = std::move(*next);
      g = std::move(next_g);
      max_error = next_error;
      accepted = true;
    }
    ++out.iterations;
    if (!accepted) break;  // no progress possible at this precision
    // Crawling along a triangle-inequality wall: no metric on these triangles nearby (spiky noise).
    small_steps = 2.0 * t < kSmallStep ? small_steps + 1 : 0;
    if (small_steps >= kMaxSmallSteps) break;
  }
  out.residual = max_error;
  if (max_error > std::sqrt(options.tolerance))
    return fail(Errc::unprocessable,
                "cetm: Newton did not converge (angle-sum error " + std::to_string(max_error) + ")");
  out.lengths.resize(chart.triangles.size());
  for (std::uint32_t f = 0; f < chart.triangles.size(); ++f) out.lengths[f] = scaled_lengths(p, out.u, f);
  return out;
}

Result<ChartUv> cetm(const Chart& chart, const CetmOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, "cetm"));
  UNFOLD_RETURN_IF_ERROR(run.check());
  if (chart.triangles.size() == 1) return param_detail::place_single_triangle(chart);
  auto metric = cetm_metric(chart, options, run);
  if (!metric) return std::unexpected(metric.error());
  auto uv = layout_from_lengths(chart, metric->lengths, run);
  if (!uv) return std::unexpected(uv.error());
  ChartUv out;
  out.uv = std::move(*uv);
  out.iterations = metric->iterations;
  out.residual = metric->residual;
  if (options.preserve_area) param_detail::normalize_area(chart, out.uv);
  for (const Eigen::Vector2d& q : out.uv)
    if (!q.allFinite()) return fail(Errc::unprocessable, "cetm: non-finite UVs");
  return out;
}

}  // namespace unfold
