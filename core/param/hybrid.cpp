#include "param/hybrid.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "param/chart_util.h"
#include "param/local_frames.h"
#include "param/lscm.h"
#include "param/target_fit.h"

namespace unfold {
namespace {

//! The scale-dependent part of one triangle's energy for a scaled rotation of scale r, where s is the scale
//! of J's closest similarity: |J - L|^2 = |J|^2 - 4 r s + 2 r^2.
double scale_energy(double r, double s, double rigidity) {
  return 2.0 * r * r - 4.0 * r * s + rigidity * (r * r - 1.0) * (r * r - 1.0);
}

//! The scale r >= 0 minimizing scale_energy: a root of rigidity r^3 + (1 - rigidity) r - s = 0 (Cardano's
//! formula, every real root tried, then two Newton steps for the digits the formula loses).
double best_scale(double s, double rigidity) {
  if (rigidity == 0.0) return s;
  const double p = (1.0 - rigidity) / rigidity, q = -s / rigidity;  // r^3 + p r + q = 0
  double roots[3];
  int count = 0;
  const double disc = 0.25 * q * q + p * p * p / 27.0;
  if (disc >= 0.0) {
    const double d = std::sqrt(disc);
    roots[count++] = std::cbrt(-0.5 * q + d) + std::cbrt(-0.5 * q - d);
  } else {
    const double m = 2.0 * std::sqrt(-p / 3.0);
    const double phi = std::acos(std::clamp(3.0 * q / (p * m), -1.0, 1.0)) / 3.0;
    for (int k = 0; k < 3; ++k) roots[count++] = m * std::cos(phi - 2.0 * std::numbers::pi * k / 3.0);
  }
  double best = 0.0;
  for (int k = 0; k < count; ++k) {
    double r = roots[k];
    for (int n = 0; n < 2; ++n) {
      const double slope = 3.0 * rigidity * r * r + 1.0 - rigidity;
      if (slope > 0.0) r -= (rigidity * r * r * r + (1.0 - rigidity) * r - s) / slope;
    }
    if (r > 0.0 && scale_energy(r, s, rigidity) < scale_energy(best, s, rigidity)) best = r;
  }
  return best;
}

//! The scaled rotation [a -b; b a] minimizing |J - L|^2 + rigidity (a^2 + b^2 - 1)^2: it points where J's
//! closest similarity does, with the best scale.
Eigen::Matrix2d best_scaled_rotation(const Eigen::Matrix2d& j, double rigidity, double& penalty) {
  const double p = 0.5 * (j(0, 0) + j(1, 1)), q = 0.5 * (j(1, 0) - j(0, 1));
  const double s = std::hypot(p, q);
  const double r = best_scale(s, rigidity);
  const double c = s > 0.0 ? p / s : 1.0, n = s > 0.0 ? q / s : 0.0;
  penalty = rigidity * (r * r - 1.0) * (r * r - 1.0);
  Eigen::Matrix2d l;
  l << r * c, -r * n, r * n, r * c;
  return l;
}

//! The local step: every triangle's best target; returns the energy of the UVs with those targets.
double local_step(const Chart& chart, const std::vector<TriangleFrame>& frames,
                  const std::vector<Eigen::Vector2d>& uv, double rigidity, std::vector<Eigen::Matrix2d>& targets) {
  double energy = 0.0;
  for (std::size_t f = 0; f < chart.triangles.size(); ++f) {
    const Eigen::Matrix2d j = jacobian(frames[f], chart.triangles[f], uv);
    double penalty = 0.0;
    targets[f] = best_scaled_rotation(j, rigidity, penalty);
    energy += frames[f].area * ((j - targets[f]).squaredNorm() + penalty);
  }
  return energy;
}

//! Triangles of positive area whose UV image is clockwise or degenerate.
std::size_t count_flips(const Chart& chart, const std::vector<TriangleFrame>& frames,
                        const std::vector<Eigen::Vector2d>& uv) {
  std::size_t flips = 0;
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    flips += frames[f].area > 0.0 && !(jacobian(frames[f], chart.triangles[f], uv).determinant() > 0.0);
  return flips;
}

LocalGlobalLoop hybrid_loop(const HybridOptions& options) {
  return {"hybrid", options.iterations, options.tolerance, options.preserve_area, {}};
}

}  // namespace

Result<ChartUv> hybrid_from(const Chart& chart, std::vector<Eigen::Vector2d> start, const HybridOptions& options,
                            RunContext& run, std::vector<double>* energies,
                            std::vector<std::vector<Eigen::Vector2d>>* iterates) {
  UNFOLD_RETURN_IF_ERROR(check_chart_and_uv(chart, start, "hybrid"));
  if (!(options.rigidity >= 0.0) || !std::isfinite(options.rigidity))
    return fail(Errc::invalid_argument, "hybrid: rigidity must be a finite number >= 0");
  if (options.iterations < 0) return fail(Errc::invalid_argument, "hybrid: iterations must be >= 0");
  if (!(options.tolerance >= 0.0)) return fail(Errc::invalid_argument, "hybrid: tolerance must be >= 0");
  UNFOLD_RETURN_IF_ERROR(run.check());

  const std::vector<TriangleFrame> frames = triangle_frames(chart);
  const LocalStep local = [&](const std::vector<Eigen::Vector2d>& uv, std::vector<Eigen::Matrix2d>& targets) {
    return local_step(chart, frames, uv, options.rigidity, targets);
  };
  LocalGlobalLoop loop = hybrid_loop(options);
  loop.count_flips = [&](const std::vector<Eigen::Vector2d>& uv) { return count_flips(chart, frames, uv); };
  return local_global(chart, frames, std::move(start), local, loop, run, energies, iterates);
}

Result<ChartUv> hybrid_prefix(const Chart& chart, const std::vector<Eigen::Vector2d>& start,
                              const std::vector<double>& energies,
                              const std::vector<std::vector<Eigen::Vector2d>>& iterates,
                              const HybridOptions& options) {
  UNFOLD_RETURN_IF_ERROR(check_chart_and_uv(chart, start, "hybrid"));
  return local_global_prefix(chart, start, energies, iterates, options.iterations, hybrid_loop(options));
}

Result<ChartUv> hybrid_start(const Chart& chart, RunContext& run) {
  return lscm(chart, LscmOptions{.preserve_area = true}, run);
}

Result<ChartUv> hybrid(const Chart& chart, const HybridOptions& options, RunContext& run) {
  auto start = hybrid_start(chart, run);
  if (!start) return std::unexpected(start.error());
  return hybrid_from(chart, std::move(start->uv), options, run);
}

}  // namespace unfold
