// CETM against invariants recomputed from its output: interior angle sums of the UV triangles are 2pi, the
// UV edge lengths are a discrete conformal change of the 3D ones (one scale factor per vertex, 1 on the
// boundary), planar and developable charts unroll isometrically, and the angle distortion matches LSCM's.
#include "param/cetm.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "metrics/metrics.h"
#include "param/chart_util.h"
#include "param/clausen.h"
#include "param/layout_from_lengths.h"
#include "param/lscm.h"
#include "param/param.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;

ChartUv run_cetm(const Chart& chart, CetmOptions options = {}) {
  RunContext run;
  auto uv = cetm(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

double qc_mean(const Chart& chart, const std::vector<Eigen::Vector2d>& uv) {
  return check_chart(chart.positions, chart.triangles, uv).qc_mean;
}

double lscm_qc(const Chart& chart) {
  RunContext run;
  auto uv = lscm(chart, {}, run);
  EXPECT_TRUE(uv);
  return uv ? qc_mean(chart, uv->uv) : 0.0;
}

std::vector<char> boundary_vertices(const Chart& chart) {
  std::vector<char> b(chart.positions.size(), 0);
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  EXPECT_TRUE(loop);
  if (loop)
    for (VertexIndex v : *loop) b[v] = 1;
  return b;
}

//! Max |2pi - sum of unsigned UV angles| over interior vertices, angles from acos of the UV edge vectors.
double max_interior_angle_error(const Chart& chart, const std::vector<Eigen::Vector2d>& uv) {
  std::vector<double> sum(chart.positions.size(), 0.0);
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = uv[t[(k + 1) % 3]] - uv[t[k]], b = uv[t[(k + 2) % 3]] - uv[t[k]];
      sum[t[k]] += std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
    }
  const std::vector<char> boundary = boundary_vertices(chart);
  double worst = 0.0;
  for (VertexIndex v = 0; v < sum.size(); ++v)
    if (!boundary[v]) worst = std::max(worst, std::abs(sum[v] - 2.0 * std::numbers::pi));
  return worst;
}

//! The UV lengths are l_ij e^{(u_i+u_j)/2} times one global scale: per triangle, the log ratios r_e of UV to
//! 3D edge lengths give u_i = r_ij + r_ik - r_jk; returns the largest spread of those per-vertex values
//! (0 for a discrete conformal map) and, through `boundary_spread`, their spread over the boundary (0 when
//! the boundary keeps its lengths up to the global scale).
double conformal_factor_spread(const Chart& chart, const std::vector<Eigen::Vector2d>& uv,
                               double* boundary_spread) {
  std::vector<double> lo(chart.positions.size(), INFINITY), hi(chart.positions.size(), -INFINITY);
  for (const Triangle& t : chart.triangles) {
    std::array<double, 3> r{};
    for (int k = 0; k < 3; ++k) {
      const VertexIndex i = t[k], j = t[(k + 1) % 3];
      r[k] = std::log((uv[i] - uv[j]).norm() / (chart.positions[i] - chart.positions[j]).norm());
    }
    for (int k = 0; k < 3; ++k) {  // corner k touches edges k and k+2, faces edge k+1
      const double u = r[k] + r[(k + 2) % 3] - r[(k + 1) % 3];
      lo[t[k]] = std::min(lo[t[k]], u), hi[t[k]] = std::max(hi[t[k]], u);
    }
  }
  const std::vector<char> boundary = boundary_vertices(chart);
  double worst = 0.0, blo = INFINITY, bhi = -INFINITY;
  for (VertexIndex v = 0; v < lo.size(); ++v) {
    worst = std::max(worst, hi[v] - lo[v]);
    if (boundary[v]) blo = std::min(blo, lo[v]), bhi = std::max(bhi, hi[v]);
  }
  *boundary_spread = bhi - blo;
  return worst;
}

//! A smooth bump z = h exp(-|p - c|^2 / (2 s^2)) over a jittered grid: a curved disc like a terrain.
TriangleMesh gaussian_bump(int n, double height) {
  TriangleMesh mesh = jittered_grid(n, 0.15, 0.0);
  for (Eigen::Vector3d& p : mesh.positions) {
    const double d2 = (p.head<2>() - Eigen::Vector2d(0.5, 0.5)).squaredNorm();
    p.z() = height * std::exp(-d2 / (2 * 0.15 * 0.15));
  }
  return mesh;
}

TEST(Clausen, MatchesKnownValuesAndDerivatives) {
  EXPECT_NEAR(param_detail::clausen2(std::numbers::pi / 2), 0.915965594177219015, 1e-15);  // Catalan
  EXPECT_NEAR(param_detail::clausen2(std::numbers::pi), 0.0, 1e-15);
  for (double x : {0.05, 0.4, 1.0, 1.5, 2.2, 3.0}) {
    const double h = 1e-5;
    const double d = (param_detail::lobachevsky(x + h) - param_detail::lobachevsky(x - h)) / (2 * h);
    EXPECT_NEAR(d, -std::log(2 * std::sin(x)), 1e-8) << x;
  }
  double series = 0.0;  // Im Li2(z) = sum z^n / n^2 inside the unit disc
  for (int n = 1; n < 200; ++n) series += std::pow(0.6, n) * std::sin(1.3 * n) / (n * n);
  EXPECT_NEAR(param_detail::im_dilog(0.6, 1.3), series, 1e-14);
}

TEST(Cetm, InteriorAngleSumsAreTwoPiInTheOutput) {
  for (const TriangleMesh& mesh :
       {fixtures::hemisphere(10, 28), jittered_hemisphere(10, 28, 0.02), gaussian_bump(24, 0.3)}) {
    const Chart chart = to_chart(mesh);
    const ChartUv uv = run_cetm(chart);
    EXPECT_LE(uv.residual, 1e-10);
    EXPECT_GE(uv.iterations, 2);  // curved: u = 0 is not the answer
    EXPECT_LT(max_interior_angle_error(chart, uv.uv), 1e-9);
    EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  }
}

TEST(Cetm, OutputIsADiscreteConformalChangeWithTheBoundaryKept) {
  const Chart chart = to_chart(jittered_hemisphere(10, 28, 0.02));
  const ChartUv uv = run_cetm(chart, {.preserve_area = false});
  double boundary_spread = 0.0;
  EXPECT_LT(conformal_factor_spread(chart, uv.uv, &boundary_spread), 1e-8);
  EXPECT_LT(boundary_spread, 1e-8);
  // Not an isometry: the curvature went somewhere.
  EXPECT_GT(edge_length_error(chart, uv.uv, 1.0), 0.1);
}

// 51k triangles: large enough that a layout whose rounding grows exponentially with depth fails (placing
// apexes from base positions gave relative errors of 2e-3 at 80k triangles).
TEST(Cetm, LayoutIsConsistentWithTheMetric) {
  const Chart chart = to_chart(gaussian_bump(160, 0.3));
  RunContext run;
  auto metric = cetm_metric(chart, {}, run);
  ASSERT_TRUE(metric) << metric.error().message;
  auto uv = layout_from_lengths(chart, metric->lengths, run);
  ASSERT_TRUE(uv);
  double worst = 0.0;  // every edge, seen from each of its triangles, has its metric length in UV
  for (std::size_t f = 0; f < chart.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Triangle& t = chart.triangles[f];
      const double l = ((*uv)[t[k]] - (*uv)[t[(k + 1) % 3]]).norm();
      worst = std::max(worst, std::abs(l - metric->lengths[f][k]) / metric->lengths[f][k]);
    }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(count_flipped(chart, *uv), 0);
}

TEST(Cetm, PlanarPatchMapsToItselfUpToASimilarity) {
  const Chart chart = to_chart(jittered_grid(30, 0.2, 0.0));
  const ChartUv uv = run_cetm(chart);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_LE(uv.residual, 1e-10);
}

TEST(Cetm, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  const ChartUv uv = run_cetm(chart);
  EXPECT_LT(edge_length_error(chart, uv.uv, 1.0), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

TEST(Cetm, AngleDistortionMatchesLscmOnSmoothDiscs) {
  for (const TriangleMesh& mesh :
       {fixtures::hemisphere(12, 32), jittered_hemisphere(14, 36, 0.01), gaussian_bump(32, 0.3)}) {
    const Chart chart = to_chart(mesh);
    const ChartUv uv = run_cetm(chart);
    const double a = qc_mean(chart, uv.uv), b = lscm_qc(chart);
    std::printf("cetm qc %.5f, lscm qc %.5f (%zu triangles)\n", a, b, chart.triangles.size());
    EXPECT_NEAR(a, b, 0.02 * b);
    EXPECT_EQ(count_flipped(chart, uv.uv), 0);
  }
}

TEST(Cetm, CorpusHeadMatchesLscm) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  const std::optional<Chart> chart = corpus_disc("scans/spot_head_open.glb");
  ASSERT_TRUE(chart);
  const ChartUv uv = run_cetm(*chart);
  const double a = qc_mean(*chart, uv.uv), b = lscm_qc(*chart);
  std::printf("spot_head_open: cetm qc %.5f, lscm qc %.5f, %d iterations, residual %.3g\n", a, b,
              uv.iterations, uv.residual);
  EXPECT_NEAR(a, b, 0.02 * b);
  EXPECT_LE(uv.residual, 1e-10);
}

TEST(Cetm, SingleTriangleDeterminismAndErrors) {
  Chart one;
  one.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  one.triangles = {{0, 1, 2}};
  const ChartUv tri = run_cetm(one);
  EXPECT_LT(edge_length_error(one, tri.uv, 1.0), 1e-12);

  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv a = run_cetm(chart), b = run_cetm(chart);
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);

  RunContext run;
  auto r = cetm(to_chart(fixtures::cube(2)), {}, run);  // closed
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  r = cetm(to_chart(annulus(6)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  r = cetm(Chart{}, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  r = cetm(chart, {.tolerance = 0.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  Chart flat = to_chart(fixtures::grid_plane(4, 4));
  flat.positions[6] = flat.positions[7];  // an interior vertex onto its neighbour: degenerate triangles
  r = cetm(flat, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);

  RunContext cancelled;
  cancelled.cancel();
  r = cetm(chart, {}, cancelled);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(Cetm, RegisteredByName) {
  auto options = method_from_name("cetm");
  ASSERT_TRUE(options);
  EXPECT_EQ(method_name(*options), "cetm");
  EXPECT_FALSE(fixes_boundary(*options));
  const Chart chart = to_chart(fixtures::cylinder_patch(12, 6, 1.0, 2.0, 1.0));
  RunContext run;
  auto uv = parameterize(chart, *options, run);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_EQ(count_flipped(chart, uv->uv), 0);
}

TEST(Cetm, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(gaussian_bump(708, 0.3));
  RunContext run;
  auto start = std::chrono::steady_clock::now();
  auto l = lscm(chart, {}, run);
  const double lscm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  start = std::chrono::steady_clock::now();
  const ChartUv uv = run_cetm(chart);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "cetm: %zu triangles: %.2f s (lscm %.2f s), %d iterations, residual %.3g, qc %.5f (lscm %.5f)\n",
      chart.triangles.size(), s, lscm_s, uv.iterations, uv.residual, qc_mean(chart, uv.uv),
      qc_mean(chart, l->uv));
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
}

// The brief's 1M-triangle disc: a grid with strong height noise (0.05 against 0.0014 cells: spiky). No
// intrinsic metric of this kind may exist on these triangles (3D angle sums up to ~5pi at saddles): the
// method may refuse (unprocessable, the pipeline then splits the chart); prints what happened.
TEST(Cetm, DISABLED_MillionTriangleJitteredGrid) {
  const Chart chart = to_chart(jittered_grid(708, 0.2, 0.05));
  RunContext run;
  auto start = std::chrono::steady_clock::now();
  auto l = lscm(chart, {}, run);
  const double lscm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(l);
  start = std::chrono::steady_clock::now();
  auto uv = cetm(chart, {}, run);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("lscm: %.2f s, qc %.5f, flips %d\n", lscm_s, qc_mean(chart, l->uv),
              count_flipped(chart, l->uv));
  if (!uv) {
    std::printf("cetm: %zu triangles: %.2f s, %s\n", chart.triangles.size(), s, uv.error().message.c_str());
    EXPECT_EQ(uv.error().code, Errc::unprocessable);
    return;
  }
  std::printf("cetm: %zu triangles: %.2f s, %d iterations, residual %.3g, qc %.5f, flips %d\n",
              chart.triangles.size(), s, uv->iterations, uv->residual, qc_mean(chart, uv->uv),
              count_flipped(chart, uv->uv));
}

}  // namespace
}  // namespace unfold
