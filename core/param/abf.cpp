#include "param/abf.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>

#include "param/angle_layout.h"
#include "param/block_matrix.h"
#include "param/chart_util.h"
#include "param/sparse_solver.h"

namespace unfold {
namespace {

constexpr double kPi = std::numbers::pi;
//! The optimal angles are clamped to [kMinAngle, pi - kMinAngle]: needles would give huge weights and
//! cotangents (one degree, as the ABF papers bound them).
constexpr double kMinAngle = kPi / 180.0;
//! A Newton step is halved until every angle stays in (0, pi), at most this many times; past that the
//! iteration has stalled against the boundary of (0, pi) (badly shaped input) and stops.
constexpr int kMaxHalvings = 10;
//! Triangles between two polls of the run context inside one assembly.
constexpr std::size_t kPollEvery = 65536;

//! Interior vertices (used, not on the boundary) numbered 0..count-1; -1 for the others.
struct Interior {
  std::vector<std::int64_t> index;
  std::int64_t count = 0;
};

Interior interior_vertices(const Chart& chart, const std::vector<VertexIndex>& boundary) {
  Interior in;
  std::vector<char> used = param_detail::used_vertices(chart);
  for (VertexIndex v : boundary) used[v] = 0;
  in.index.assign(chart.positions.size(), -1);
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) in.index[v] = in.count++;
  return in;
}

//! The 3D corner angles, atan2(|e1 x e2|, e1 . e2): 0 at a collapsed corner rather than NaN.
std::vector<double> angles_3d(const Chart& chart) {
  std::vector<double> theta(3 * chart.triangles.size());
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    const Triangle& t = chart.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e1 = chart.positions[t[(k + 1) % 3]] - chart.positions[t[k]];
      const Eigen::Vector3d e2 = chart.positions[t[(k + 2) % 3]] - chart.positions[t[k]];
      theta[3 * f + k] = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
    }
  }
  return theta;
}

//! ABF's optimal angles: the 3D angles scaled to sum to 2 pi around each interior vertex, then clamped.
std::vector<double> optimal_angles(const Chart& chart, const Interior& in) {
  std::vector<double> beta = angles_3d(chart);
  std::vector<double> sum(static_cast<std::size_t>(in.count), 0.0);
  for (std::size_t c = 0; c < beta.size(); ++c)
    if (const std::int64_t v = in.index[chart.triangles[c / 3][c % 3]]; v >= 0) sum[v] += beta[c];
  for (std::size_t c = 0; c < beta.size(); ++c) {
    const std::int64_t v = in.index[chart.triangles[c / 3][c % 3]];
    if (v >= 0 && sum[v] > 0.0) beta[c] *= 2.0 * kPi / sum[v];
    beta[c] = std::clamp(beta[c], kMinAngle, kPi - kMinAngle);
  }
  return beta;
}

//! The Newton iterate: the angles and the Lagrange multipliers of the three kinds of constraints.
struct State {
  std::vector<double> alpha;         //!< per corner
  std::vector<double> lambda_tri;    //!< per triangle
  std::vector<double> lambda_plan;   //!< per interior vertex: angle sum
  std::vector<double> lambda_wheel;  //!< per interior vertex: wheel condition
};

//! The constraint values at the angles: triangle sums - pi, vertex sums - 2 pi, and the wheel conditions
//! sum log sin(next corner) - log sin(previous corner) around each interior vertex.
struct Constraints {
  std::vector<double> tri, plan, wheel;
  double largest = 0.0;  //!< max absolute value (infinite when an angle leaves (0, pi))
};

Constraints constraints(const Chart& chart, const Interior& in, const std::vector<double>& alpha) {
  Constraints c;
  c.tri.assign(chart.triangles.size(), -kPi);
  c.plan.assign(static_cast<std::size_t>(in.count), -2.0 * kPi);
  c.wheel.assign(static_cast<std::size_t>(in.count), 0.0);
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    const double* a = &alpha[3 * f];
    for (int k = 0; k < 3; ++k) {
      c.tri[f] += a[k];
      const std::int64_t v = in.index[chart.triangles[f][k]];
      if (v < 0) continue;
      c.plan[v] += a[k];
      c.wheel[v] += std::log(std::sin(a[(k + 1) % 3])) - std::log(std::sin(a[(k + 2) % 3]));
    }
  }
  for (const auto* values : {&c.tri, &c.plan, &c.wheel})
    for (double x : *values) c.largest = std::max(c.largest, std::isfinite(x) ? std::abs(x) : INFINITY);
  return c;
}

//! One triangle's share of the reduced system: its corners' inverse Hessian, its rows of the vertex
//! constraints' Jacobian J2 (two per corner: angle sum, wheel) and minus the Lagrangian's gradient.
struct LocalSystem {
  Eigen::Vector3d inv_hessian;           //!< Lambda^-1 per corner
  Eigen::Matrix<double, 6, 3> jacobian;  //!< rows 2p, 2p+1: the constraints of the vertex at corner p
  Eigen::Vector3d minus_gradient;        //!< b1 = -grad_alpha L
  double minus_tri = 0.0;                //!< b2 of the triangle sum: -(sum - pi)
};

LocalSystem local_system(const Chart& chart, const Interior& in, const std::vector<double>& beta,
                         const State& s, const Constraints& c, std::size_t f) {
  LocalSystem l;
  l.jacobian.setZero();
  const Triangle& t = chart.triangles[f];
  const double* a = &s.alpha[3 * f];
  const Eigen::Vector3d cot(1.0 / std::tan(a[0]), 1.0 / std::tan(a[1]), 1.0 / std::tan(a[2]));
  std::int64_t v[3];
  for (int p = 0; p < 3; ++p) v[p] = in.index[t[p]];
  for (int k = 0; k < 3; ++k) {
    const double b = beta[3 * f + k], w = 1.0 / (b * b);
    // Corner k is the next corner of the vertex at k+2 (wheel term +cot) and the previous one of the vertex
    // at k+1 (wheel term -cot).
    const std::int64_t as_next = v[(k + 2) % 3], as_prev = v[(k + 1) % 3];
    double gradient = 2.0 * w * (a[k] - b) + s.lambda_tri[f];
    if (v[k] >= 0) gradient += s.lambda_plan[v[k]];
    if (as_next >= 0) gradient += s.lambda_wheel[as_next] * cot[k];
    if (as_prev >= 0) gradient -= s.lambda_wheel[as_prev] * cot[k];
    // ABF++'s Hessian: the energy's alone, without the wheel terms' curvature (which can make it indefinite);
    // measured on noisy hemispheres, the exact diagonal where positive converges no faster.
    l.inv_hessian[k] = 0.5 / w;
    l.minus_gradient[k] = -gradient;
  }
  for (int p = 0; p < 3; ++p) {
    if (v[p] < 0) continue;
    l.jacobian(2 * p, p) = 1.0;
    l.jacobian(2 * p + 1, (p + 1) % 3) = cot[(p + 1) % 3];
    l.jacobian(2 * p + 1, (p + 2) % 3) = -cot[(p + 2) % 3];
  }
  l.minus_tri = -c.tri[f];
  return l;
}

//! The Newton step's increments.
struct Step {
  std::vector<double> alpha, lambda_tri, lambda_plan, lambda_wheel;
};

//! ABF++'s reduction of the KKT system [Lambda J^T; J 0] [d_alpha; d_lambda] = [b1; b2]: d_alpha =
//! Lambda^-1 (b1 - J^T d_lambda); the triangle rows J1 Lambda^-1 J1^T are diagonal and are eliminated per
//! triangle, leaving S d_lambda2 = r with S = sum_t J2_t (Lambda^-1 - Lambda^-1 1 1^T Lambda^-1 / D) J2_t^T.
Result<Step> newton_step(const Chart& chart, const Interior& in, const std::vector<double>& beta,
                         const State& s, const Constraints& c, param_detail::TriangleBlockMatrix& schur,
                         SparseSpdSolver& solver, RunContext& run) {
  const std::size_t faces = chart.triangles.size();
  Step d;
  d.alpha.resize(3 * faces);
  d.lambda_tri.resize(faces);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * in.count);
  for (std::int64_t v = 0; v < in.count; ++v) rhs[2 * v] = c.plan[v], rhs[2 * v + 1] = c.wheel[v];
  schur.set_zero();
  for (std::size_t f = 0; f < faces; ++f) {
    if (f % kPollEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const LocalSystem l = local_system(chart, in, beta, s, c, f);
    const double diagonal = l.inv_hessian.sum();
    const double r1 = l.inv_hessian.dot(l.minus_gradient) - l.minus_tri;
    const Eigen::Matrix3d m =
        Eigen::Matrix3d(l.inv_hessian.asDiagonal()) - l.inv_hessian * l.inv_hessian.transpose() / diagonal;
    const Eigen::Vector3d reduced =
        l.inv_hessian.cwiseProduct(l.minus_gradient) - l.inv_hessian * (r1 / diagonal);
    const Triangle& t = chart.triangles[f];
    for (int p = 0; p < 3; ++p) {
      const std::int64_t vp = in.index[t[p]];
      if (vp < 0) continue;
      const Eigen::Matrix<double, 2, 3> jp = l.jacobian.middleRows<2>(2 * p);
      rhs.segment<2>(2 * vp) += jp * reduced;
      for (int q = p; q < 3; ++q) schur.add(f, p, q, jp * m * l.jacobian.middleRows<2>(2 * q).transpose());
    }
  }
  Eigen::VectorXd lambda2 = Eigen::VectorXd::Zero(2 * in.count);
  if (in.count > 0) {
    UNFOLD_RETURN_IF_ERROR(solver.refactor(schur.lower()));
    auto solved = solver.solve(rhs);
    if (!solved) return std::unexpected(solved.error());
    lambda2 = std::move(*solved);
  }
  d.lambda_plan.resize(static_cast<std::size_t>(in.count));
  d.lambda_wheel.resize(static_cast<std::size_t>(in.count));
  for (std::int64_t v = 0; v < in.count; ++v)
    d.lambda_plan[v] = lambda2[2 * v], d.lambda_wheel[v] = lambda2[2 * v + 1];
  for (std::size_t f = 0; f < faces; ++f) {
    if (f % kPollEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const LocalSystem l = local_system(chart, in, beta, s, c, f);
    Eigen::Vector3d y = Eigen::Vector3d::Zero();  // J2_t^T d_lambda2
    for (int p = 0; p < 3; ++p)
      if (const std::int64_t vp = in.index[chart.triangles[f][p]]; vp >= 0)
        y += l.jacobian.middleRows<2>(2 * p).transpose() * lambda2.segment<2>(2 * vp);
    const double diagonal = l.inv_hessian.sum();
    const double r1 = l.inv_hessian.dot(l.minus_gradient) - l.minus_tri;
    d.lambda_tri[f] = (r1 - l.inv_hessian.dot(y)) / diagonal;
    for (int k = 0; k < 3; ++k)
      d.alpha[3 * f + k] = l.inv_hessian[k] * (l.minus_gradient[k] - d.lambda_tri[f] - y[k]);
  }
  for (double x : d.alpha)
    if (!std::isfinite(x)) return fail(Errc::unprocessable, "abf: the Newton step is not finite");
  return d;
}

//! The largest fraction 2^-h of the step that keeps every angle in (0, pi), or 0 when there is none.
double step_fraction(const std::vector<double>& alpha, const std::vector<double>& d_alpha) {
  double fraction = 1.0;
  for (int h = 0; h <= kMaxHalvings; ++h, fraction *= 0.5) {
    bool inside = true;
    for (std::size_t c = 0; c < alpha.size() && inside; ++c) {
      const double a = alpha[c] + fraction * d_alpha[c];
      inside = a > 0.0 && a < kPi;
    }
    if (inside) return fraction;
  }
  return 0.0;
}

void apply(std::vector<double>& x, const std::vector<double>& dx, double fraction) {
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += fraction * dx[i];
}

Status check_options(const AbfOptions& options) {
  if (options.max_iterations < 0) return fail(Errc::invalid_argument, "abf: max_iterations must be >= 0");
  if (!(options.tolerance >= 0.0) || !std::isfinite(options.tolerance))
    return fail(Errc::invalid_argument, "abf: tolerance must be a finite number >= 0");
  return {};
}

Status check_triangles(const Chart& chart) {
  for (const Triangle& t : chart.triangles)
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
      return fail(Errc::unprocessable, "abf: a triangle repeats a vertex");
  return {};
}

//! The checks and the Newton iterations; `boundary` receives the chart's boundary loop for the layout.
Result<AbfAngles> solve_angles(const Chart& chart, const AbfOptions& options, RunContext& run,
                               std::vector<VertexIndex>& boundary) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, "abf"));
  UNFOLD_RETURN_IF_ERROR(check_options(options));
  UNFOLD_RETURN_IF_ERROR(check_triangles(chart));
  auto loop = param_detail::disc_boundary_loop(chart, "abf");
  if (!loop) return std::unexpected(loop.error());
  boundary = std::move(*loop);
  UNFOLD_RETURN_IF_ERROR(run.check());

  const Interior in = interior_vertices(chart, boundary);
  // The Schur complement's indices are Eigen's default int: 3 per interior vertex, 4 per shared edge.
  if (3 * static_cast<double>(in.count) + 12 * static_cast<double>(chart.triangles.size()) >= INT_MAX)
    return fail(Errc::too_large, "abf: the chart is too large for one sparse system");
  const std::vector<double> beta = optimal_angles(chart, in);
  State s{beta, std::vector<double>(chart.triangles.size(), 0.0),
          std::vector<double>(static_cast<std::size_t>(in.count), 0.0),
          std::vector<double>(static_cast<std::size_t>(in.count), 0.0)};
  Constraints c = constraints(chart, in, s.alpha);
  AbfAngles best{s.alpha, 0, c.largest};
  param_detail::TriangleBlockMatrix schur(chart, in.index, in.count);
  SparseSpdSolver solver;  // the Schur complement's pattern is fixed: analyzed once, re-factored each step
  for (int it = 0; it < options.max_iterations && c.largest > options.tolerance; ++it) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    run.progress("abf", static_cast<double>(it) / options.max_iterations);
    auto d = newton_step(chart, in, beta, s, c, schur, solver, run);
    if (!d && (it == 0 || d.error().code != Errc::unprocessable)) return std::unexpected(d.error());
    if (!d) break;  // the reduced system became singular on the way (needle angles): keep the best so far
    const double fraction = step_fraction(s.alpha, d->alpha);
    if (fraction == 0.0) break;  // stalled: keep the best so far
    apply(s.alpha, d->alpha, fraction);
    apply(s.lambda_tri, d->lambda_tri, fraction);
    apply(s.lambda_plan, d->lambda_plan, fraction);
    apply(s.lambda_wheel, d->lambda_wheel, fraction);
    c = constraints(chart, in, s.alpha);
    if (c.largest < best.residual) best.angles = s.alpha, best.residual = c.largest;
    best.iterations = it + 1;
  }
  for (double a : best.angles)
    if (!(std::isfinite(a) && a > 0.0 && a < kPi))
      return fail(Errc::unprocessable, "abf: the solved angles are not finite or not in (0, pi)");
  return best;
}

}  // namespace

Result<AbfAngles> abf_angles(const Chart& chart, const AbfOptions& options, RunContext& run) {
  std::vector<VertexIndex> boundary;
  return solve_angles(chart, options, run, boundary);
}

Result<ChartUv> abf(const Chart& chart, const AbfOptions& options, RunContext& run) {
  std::vector<VertexIndex> boundary;
  auto angles = solve_angles(chart, options, run, boundary);
  if (!angles) return std::unexpected(angles.error());
  UNFOLD_RETURN_IF_ERROR(run.check());
  if (chart.triangles.size() == 1) {
    ChartUv out = param_detail::place_single_triangle(chart);  // isometric: nothing to rescale
    out.iterations = angles->iterations;
    out.residual = angles->residual;
    return out;
  }
  auto out = param_detail::layout_from_angles(chart, angles->angles, boundary, "abf", run);
  if (!out) return std::unexpected(out.error());
  out->iterations = angles->iterations;
  out->residual = angles->residual;
  if (options.preserve_area) param_detail::normalize_area(chart, out->uv);
  for (const Eigen::Vector2d& p : out->uv)
    if (!p.allFinite()) return fail(Errc::unprocessable, "abf: non-finite UVs");
  return out;
}

}  // namespace unfold
