// Spectral conformal parameterization: exact on planar and developable charts, the minimizer of the
// conformal energy over the boundary-mass sphere (checked against LSCM and perturbations with an independent
// energy), close to LSCM on a disc, and qc mean falling toward 1 as a hemisphere is refined.
#include "param/scp.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "metrics/metrics.h"
#include "param/chart_util.h"
#include "param/lscm.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;

ChartUv run_scp(const Chart& chart, ScpOptions options = {}) {
  RunContext run;
  auto uv = scp(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

double qc_mean(const Chart& chart, const std::vector<Eigen::Vector2d>& uv) {
  return check_chart(chart.positions, chart.triangles, uv).qc_mean;
}

//! E_C / |x|_B^2 after moving the boundary's mass-weighted centroid to the origin: what SCP minimizes,
//! computed independently (energy from Cauchy-Riemann residuals, mass = half of each adjacent boundary edge).
double rayleigh_quotient(const Chart& chart, std::vector<Eigen::Vector2d> uv) {
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  EXPECT_TRUE(loop);
  const std::size_t nb = loop->size();
  std::vector<double> mass(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const VertexIndex prev = (*loop)[(k + nb - 1) % nb], v = (*loop)[k], next = (*loop)[(k + 1) % nb];
    mass[k] = 0.5 * ((chart.positions[v] - chart.positions[prev]).norm() +
                     (chart.positions[next] - chart.positions[v]).norm());
  }
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double total = 0.0;
  for (std::size_t k = 0; k < nb; ++k) centroid += mass[k] * uv[(*loop)[k]], total += mass[k];
  centroid /= total;
  for (Eigen::Vector2d& p : uv) p -= centroid;
  double norm = 0.0;
  for (std::size_t k = 0; k < nb; ++k) norm += mass[k] * uv[(*loop)[k]].squaredNorm();
  return conformal_energy(chart, uv) / norm;
}

TEST(Scp, PlanarPatchMapsToItselfUpToASimilarity) {
  const Chart chart = to_chart(jittered_grid(30, 0.2, 0.0));
  const ChartUv uv = run_scp(chart);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_LE(uv.residual, 1e-12);
  EXPECT_GE(uv.iterations, 1);
}

TEST(Scp, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  const ChartUv uv = run_scp(chart);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

TEST(Scp, MinimizesTheNormalizedConformalEnergy) {
  const Chart chart = to_chart(jittered_hemisphere(10, 28, 0.02));
  const ChartUv uv = run_scp(chart);
  const double q = rayleigh_quotient(chart, uv.uv);
  RunContext run;
  auto lscm_uv = lscm(chart, {}, run);
  ASSERT_TRUE(lscm_uv);
  EXPECT_LT(q, rayleigh_quotient(chart, lscm_uv->uv) * (1 + 1e-9));
  for (VertexIndex v = 0; v < chart.positions.size(); v += 11) {
    std::vector<Eigen::Vector2d> moved = uv.uv;
    moved[v] += Eigen::Vector2d(1e-3, -2e-3);
    EXPECT_GT(rayleigh_quotient(chart, moved), q) << "vertex " << v;
  }
}

// SCP and LSCM minimize the same energy under different normalizations (boundary mass vs two pins): on a
// smooth disc their angle distortion agrees to 0.1 %.
TEST(Scp, AgreesWithLscmOnADisc) {
  for (const TriangleMesh& mesh : {fixtures::hemisphere(12, 32), jittered_hemisphere(14, 36, 0.01)}) {
    const Chart chart = to_chart(mesh);
    RunContext run;
    auto lscm_uv = lscm(chart, {}, run);
    ASSERT_TRUE(lscm_uv);
    const ChartUv uv = run_scp(chart);
    const double a = qc_mean(chart, uv.uv), b = qc_mean(chart, lscm_uv->uv);
    EXPECT_NEAR(a, b, 1e-3 * b);
    EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  }
}

TEST(Scp, QcMeanFallsTowardOneAsAHemisphereIsRefined) {
  double previous = 1e9;
  for (int k : {1, 2, 4, 8}) {
    const Chart chart = to_chart(fixtures::hemisphere(4 * k, 12 * k));
    const double qc = qc_mean(chart, run_scp(chart).uv);
    std::printf("hemisphere(%d, %d): qc mean %.6f\n", 4 * k, 12 * k, qc);
    EXPECT_GT(qc, 1.0);
    EXPECT_LT(qc - 1.0, 0.6 * (previous - 1.0)) << k;  // first order: halves with the edge length
    previous = qc;
  }
  EXPECT_LT(previous, 1.025);
}

TEST(Scp, ReportsIterationsAndResidual) {
  const Chart chart = to_chart(fixtures::hemisphere(12, 32));
  const ChartUv uv = run_scp(chart, {.tolerance = 1e-12});
  EXPECT_GE(uv.iterations, 2);  // curved: the start vector is not the answer
  EXPECT_LE(uv.residual, 1e-12);
  const ChartUv one = run_scp(chart, {.max_iterations = 1});
  EXPECT_EQ(one.iterations, 1);
  EXPECT_GT(one.residual, uv.residual);
}

TEST(Scp, SingleTriangleDeterminismAndErrors) {
  Chart one;
  one.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  one.triangles = {{0, 1, 2}};
  const ChartUv tri = run_scp(one);
  EXPECT_LT(edge_length_error(one, tri.uv, 1.0), 1e-12);
  EXPECT_GT(signed_area(tri.uv, one.triangles[0]), 0.0);

  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv a = run_scp(chart), b = run_scp(chart);
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);

  RunContext run;
  auto r = scp(to_chart(fixtures::cube(2)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  RunContext cancelled;
  cancelled.cancel();
  r = scp(chart, {}, cancelled);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(Scp, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(jittered_grid(708, 0.2, 0.0));  // 0.2 cells: no triangle folds
  const auto start = std::chrono::steady_clock::now();
  const ChartUv uv = run_scp(chart);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("scp: %zu triangles: %.2f s, %d iterations, residual %.3g\n", chart.triangles.size(), seconds,
              uv.iterations, uv.residual);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
}

// Curved: inverse iteration needs more than one step here.
TEST(Scp, DISABLED_MillionTriangleHemisphere) {
  const Chart chart = to_chart(fixtures::hemisphere(400, 1250));
  const auto start = std::chrono::steady_clock::now();
  const ChartUv uv = run_scp(chart);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("scp: %zu triangles: %.2f s, %d iterations, residual %.3g, qc %.4f\n", chart.triangles.size(),
              seconds, uv.iterations, uv.residual, qc_mean(chart, uv.uv));
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
}

}  // namespace
}  // namespace unfold
