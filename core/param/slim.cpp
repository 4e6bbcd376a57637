#include "param/slim.h"

#include <omp.h>

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "param/chart_util.h"
#include "param/cholmod_factor.h"
#include "param/local_frames.h"
#include "param/tutte.h"

namespace unfold {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
//! The line search starts at this fraction of the largest step that keeps every triangle unflipped.
constexpr double kSafeFraction = 0.8;
//! Backtracking halvings before an iteration gives up (the energy can no longer be lowered along the step).
constexpr int kMaxHalvings = 60;

//! A CHOLMOD Cholesky factorization whose symbolic analysis is done once for a fixed sparsity pattern and
//! whose numeric factorization is redone each iteration. Owns its cholmod_common (no state shared between
//! jobs); its BLAS calls take the lock of param/cholmod_factor.h.
class RefactoringSolver {
 public:
  RefactoringSolver() {
    llt_.setMode(Eigen::CholmodAuto);
    cholmod_common& common = llt_.cholmod();
    common.print = 0;
    common.nmethods = 1;  // AMD only, as in SparseSpdSolver: METIS saves little on mesh graphs
    common.method[0].ordering = CHOLMOD_AMD;
    common.postorder = 1;
  }

  Status factor(const Eigen::SparseMatrix<double>& lower) {
    cholmod_common& common = llt_.cholmod();
    omp_set_num_threads(1);  // one thread per job, as in SparseSpdSolver (this thread's OpenMP state only)
    try {
      if (!analyzed_) {
        llt_.analyzePattern(lower);
        if (common.status < CHOLMOD_OK) return fail(Errc::internal, "slim: CHOLMOD analysis failed");
        analyzed_ = true;
      }
      const auto blas = blas_lock(llt_);
      llt_.factorize(lower);
    } catch (const std::exception& e) {
      return fail(Errc::internal, std::string("slim: sparse factorization failed: ") + e.what());
    }
    if (common.status == CHOLMOD_NOT_POSDEF || llt_.info() != Eigen::Success)
      return fail(Errc::unprocessable, "slim: the system is not positive definite (disconnected chart?)");
    if (common.status < CHOLMOD_OK) return fail(Errc::internal, "slim: CHOLMOD factorization failed");
    return {};
  }

  Result<Eigen::VectorXd> solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x;
    try {
      const auto blas = blas_lock(llt_);
      x = llt_.solve(b);
    } catch (const std::exception& e) {
      return fail(Errc::internal, std::string("slim: sparse solve failed: ") + e.what());
    }
    if (llt_.info() != Eigen::Success || llt_.cholmod().status < CHOLMOD_OK)
      return fail(Errc::internal, "slim: CHOLMOD solve failed");
    return x;
  }

 private:
  Cholmod llt_;
  bool analyzed_ = false;
};

//! The lower triangle's sparsity pattern (all entries zero): a full 2x2 block for every edge and vertex.
Eigen::SparseMatrix<double> pattern(const Chart& chart, const FreeVertices& unknowns) {
  std::vector<std::uint64_t> keys;
  keys.reserve(3 * chart.triangles.size());
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::int64_t a = unknowns.index[t[k]], b = unknowns.index[t[(k + 1) % 3]];
      if (a < 0 || b < 0) continue;
      const auto hi = static_cast<std::uint64_t>(std::max(a, b)),
                 lo = static_cast<std::uint64_t>(std::min(a, b));
      keys.push_back((hi << 32) | lo);
    }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(4 * keys.size() + 3 * static_cast<std::size_t>(unknowns.count));
  for (std::uint64_t key : keys) {
    const auto hi = static_cast<std::int64_t>(key >> 32), lo = static_cast<std::int64_t>(key & 0xFFFFFFFFu);
    for (int j = 0; j < 2; ++j)
      for (int m = 0; m < 2; ++m) triplets.emplace_back(2 * hi + j, 2 * lo + m, 0.0);
  }
  for (std::int64_t s = 0; s < unknowns.count; ++s) {
    triplets.emplace_back(2 * s, 2 * s, 0.0);
    triplets.emplace_back(2 * s + 1, 2 * s, 0.0);
    triplets.emplace_back(2 * s + 1, 2 * s + 1, 0.0);
  }
  Eigen::SparseMatrix<double> lower(2 * unknowns.count, 2 * unknowns.count);
  lower.setFromTriplets(triplets.begin(), triplets.end());
  lower.makeCompressed();
  return lower;
}

//! Symmetric Dirichlet energy sum_t area_t |J|^2 (1 + 1/det(J)^2); infinite as soon as a triangle flips.
double energy(const Chart& chart, const std::vector<TriangleFrame>& frames,
              const std::vector<Eigen::Vector2d>& uv) {
  double e = 0.0;
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    if (frames[f].area == 0.0) continue;
    const Eigen::Matrix2d j = jacobian(frames[f], chart.triangles[f], uv);
    const double det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
    if (!(det > 0.0)) return kInfinity;
    e += frames[f].area * j.squaredNorm() * (1.0 + 1.0 / (det * det));
  }
  return e;
}

//! SLIM's reweighting of one triangle: the proxy |W (J - R)|^2 with R the closest rotation to J and
//! W^T W = U diag(s_i^2) U^T, s_i^2 = f'(sigma_i) / (2 (sigma_i - 1)) = (sigma+1)(sigma^2+1)/sigma^3 for the
//! symmetric Dirichlet f(sigma) = sigma^2 + sigma^-2. J = U diag(sigma) V^T by the closed-form 2x2 SVD.
struct Proxy {
  Eigen::Matrix2d metric;    //!< W^T W
  Eigen::Matrix2d rotation;  //!< R = U V^T
};

Proxy reweight(const Eigen::Matrix2d& j) {
  const double e = 0.5 * (j(0, 0) + j(1, 1)), f = 0.5 * (j(0, 0) - j(1, 1));
  const double g = 0.5 * (j(1, 0) + j(0, 1)), h = 0.5 * (j(1, 0) - j(0, 1));
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  const double a1 = std::atan2(g, f), a2 = std::atan2(h, e);
  const double phi = 0.5 * (a2 + a1);  // U = Rot(phi), V^T = Rot((a2 - a1) / 2), U V^T = Rot(a2)
  const double s1 = q + r, s2 = std::max(q - r, 1e-300);
  auto weight = [](double s) { return (s + 1.0) * (s * s + 1.0) / (s * s * s); };
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix2d u;
  u << c, -s, s, c;
  Proxy p;
  p.metric = u * Eigen::Vector2d(weight(s1), weight(s2)).asDiagonal() * u.transpose();
  p.rotation << std::cos(a2), -std::sin(a2), std::sin(a2), std::cos(a2);
  return p;
}

//! The global step's normal equations: for every triangle, area * M_jm * (G^T G) blocks and
//! area * G^T (M R)^T on the right; the pinned vertex's blocks move to the right-hand side.
void assemble(const Chart& chart, const std::vector<TriangleFrame>& frames, const FreeVertices& unknowns,
              const std::vector<Eigen::Vector2d>& uv, Eigen::SparseMatrix<double>& lower,
              Eigen::VectorXd& rhs) {
  std::fill(lower.valuePtr(), lower.valuePtr() + lower.nonZeros(), 0.0);
  rhs.setZero(2 * unknowns.count);
  const Eigen::Vector2d pin = uv[unknowns.pin];
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    const TriangleFrame& frame = frames[f];
    if (frame.area == 0.0) continue;
    const Triangle& t = chart.triangles[f];
    const Proxy proxy = reweight(jacobian(frame, t, uv));
    const Eigen::Matrix3d k = frame.area * frame.grad.transpose() * frame.grad;
    const Eigen::Matrix2d mr = frame.area * proxy.metric * proxy.rotation;
    for (int a = 0; a < 3; ++a) {
      const std::int64_t ia = unknowns.index[t[a]];
      if (ia < 0) continue;
      rhs.segment<2>(2 * ia) += mr * frame.grad.col(a);
      for (int b = 0; b < 3; ++b) {
        const std::int64_t ib = unknowns.index[t[b]];
        const Eigen::Matrix2d block = k(a, b) * proxy.metric;
        if (ib < 0) {
          if (t[b] == unknowns.pin) rhs.segment<2>(2 * ia) -= block * pin;
          continue;
        }
        for (int j = 0; j < 2; ++j)
          for (int m = 0; m < 2; ++m) {
            const std::int64_t r = 2 * ia + j, c = 2 * ib + m;
            if (r >= c) lower.coeffRef(r, c) += block(j, m);
          }
      }
    }
  }
}

//! The smallest t > 0 where the triangle's signed area along uv + t d reaches zero (infinity if never).
double first_flip(const std::vector<Eigen::Vector2d>& uv, const std::vector<Eigen::Vector2d>& d,
                  const Triangle& t) {
  const Eigen::Vector2d b = uv[t[1]] - uv[t[0]], c = uv[t[2]] - uv[t[0]];
  const Eigen::Vector2d db = d[t[1]] - d[t[0]], dc = d[t[2]] - d[t[0]];
  auto cross = [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
    return x.x() * y.y() - x.y() * y.x();
  };
  const double qa = cross(db, dc), qb = cross(b, dc) + cross(db, c), qc = cross(b, c);  // qa t^2 + qb t + qc
  double best = kInfinity;
  auto consider = [&](double root) {
    if (root > 0.0 && root < best) best = root;
  };
  if (qa == 0.0) {
    if (qb != 0.0) consider(-qc / qb);
    return best;
  }
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return best;
  const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));  // the stable pair of roots
  if (q != 0.0) consider(qc / q);
  consider(q / qa);
  return best;
}

double max_step(const Chart& chart, const std::vector<TriangleFrame>& frames,
                const std::vector<Eigen::Vector2d>& uv, const std::vector<Eigen::Vector2d>& d) {
  double t = kInfinity;
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    if (frames[f].area != 0.0) t = std::min(t, first_flip(uv, d, chart.triangles[f]));
  return t;
}

//! One SLIM iteration. Returns the new energy (== `current` when no step lowered it).
Result<double> iterate(const Chart& chart, const std::vector<TriangleFrame>& frames, const FreeVertices& unknowns,
                       RefactoringSolver& solver, Eigen::SparseMatrix<double>& lower,
                       std::vector<Eigen::Vector2d>& uv, double current) {
  Eigen::VectorXd rhs;
  assemble(chart, frames, unknowns, uv, lower, rhs);
  UNFOLD_RETURN_IF_ERROR(solver.factor(lower));
  auto x = solver.solve(rhs);
  if (!x) return std::unexpected(x.error());
  if (!x->allFinite()) return fail(Errc::unprocessable, "slim: the solve produced non-finite UVs");
  std::vector<Eigen::Vector2d> d(uv.size(), Eigen::Vector2d::Zero());
  for (VertexIndex v = 0; v < uv.size(); ++v)
    if (const std::int64_t s = unknowns.index[v]; s >= 0) d[v] = x->segment<2>(2 * s) - uv[v];

  double t = std::min(1.0, kSafeFraction * max_step(chart, frames, uv, d));
  std::vector<Eigen::Vector2d> trial(uv.size());
  for (int halving = 0; halving < kMaxHalvings; ++halving, t *= 0.5) {
    for (std::size_t v = 0; v < uv.size(); ++v) trial[v] = uv[v] + t * d[v];
    const double e = energy(chart, frames, trial);
    if (e < current) {
      uv.swap(trial);
      return e;
    }
  }
  return current;
}

Status check_start(const Chart& chart, const std::vector<TriangleFrame>& frames,
                   const std::vector<Eigen::Vector2d>& uv) {
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    if (frames[f].area != 0.0 && !(param_detail::twice_signed_uv_area(uv, chart.triangles[f]) > 0.0))
      return fail(Errc::unprocessable, "slim: the start has a flipped or degenerate triangle");
  return {};
}

}  // namespace

Result<ChartUv> slim_from(const Chart& chart, std::vector<Eigen::Vector2d> start, const SlimOptions& options,
                          RunContext& run, std::vector<double>* energies) {
  UNFOLD_RETURN_IF_ERROR(check_chart_and_uv(chart, start, "slim"));
  if (options.iterations < 0) return fail(Errc::invalid_argument, "slim: iterations must be >= 0");
  if (!(options.tolerance >= 0.0)) return fail(Errc::invalid_argument, "slim: tolerance must be >= 0");
  UNFOLD_RETURN_IF_ERROR(run.check());

  const std::vector<TriangleFrame> frames = triangle_frames(chart);
  double area = 0.0;
  for (const TriangleFrame& f : frames) area += f.area;
  if (!(area > 0.0)) return fail(Errc::unprocessable, "slim: the chart has no area");
  UNFOLD_RETURN_IF_ERROR(check_start(chart, frames, start));
  const FreeVertices unknowns = number_free_vertices(chart);

  ChartUv out;
  out.uv = std::move(start);
  double e = energy(chart, frames, out.uv);
  if (!std::isfinite(e)) return fail(Errc::unprocessable, "slim: the start's energy is not finite");
  if (energies) energies->assign(1, e / area);

  if (options.iterations > 0 && unknowns.count > 0) {
    RefactoringSolver solver;
    Eigen::SparseMatrix<double> lower = pattern(chart, unknowns);
    for (int it = 0; it < options.iterations; ++it) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      run.progress("slim", static_cast<double>(it) / options.iterations);
      auto next = iterate(chart, frames, unknowns, solver, lower, out.uv, e);
      if (!next) return std::unexpected(next.error());
      const double before = e;
      e = *next;
      ++out.iterations;
      if (energies) energies->push_back(e / area);
      if (!(before - e > options.tolerance * before)) break;
    }
  }
  out.residual = e / area - 4.0;
  if (options.preserve_area) param_detail::normalize_area(chart, out.uv);
  return out;
}

Result<ChartUv> slim(const Chart& chart, const SlimOptions& options, RunContext& run) {
  auto start = tutte(chart, TutteOptions{.boundary = BoundaryShape::circle, .preserve_area = true}, run);
  if (!start) return std::unexpected(start.error());
  return slim_from(chart, std::move(start->uv), options, run);
}

}  // namespace unfold
