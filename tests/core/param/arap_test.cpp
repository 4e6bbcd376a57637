// ARAP against invariants that could fail: planar and developable charts come out as rigid motions (no
// rescaling), a distorted start is pulled back to the isometry, the energy never rises between iterations,
// and a hemisphere's area distortion is at most half of LSCM's.
#include "param/arap.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "io/scene.h"
#include "mesh/topology.h"
#include "param/lscm.h"
#include "segment/segment.h"
#include "support/corpus.h"
#include "support/fixtures.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using test_meshes::to_chart;
using test_meshes::hash_unit;
using test_meshes::jittered_plane;
using test_meshes::signed_area;
using test_meshes::area3;
using test_meshes::l2_stretch;
using test_meshes::edge_length_error;
using test_meshes::mean_abs_log_area_ratio;
using test_meshes::corpus_disc;


ChartUv run_arap(const Chart& chart, ArapOptions options = {}) {
  RunContext run;
  auto uv = arap(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

TEST(Arap, PlanarPatchMapsToItselfRigidly) {
  const Chart chart = to_chart(jittered_plane(20, 15));
  const ChartUv uv = run_arap(chart, {.preserve_area = false});
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_LT(uv.residual, 1e-12);
}

// The real test of the local/global loop: from a scaled, rotated and noisy start it must find the rigid map
// again, at the 3D scale, without any rescaling.
TEST(Arap, DistortedPlanarStartReturnsToTheIsometry) {
  const Chart chart = to_chart(jittered_plane(12, 8));
  std::vector<Eigen::Vector2d> start(chart.positions.size());
  const Eigen::Rotation2Dd turn(0.7);
  for (std::size_t v = 0; v < start.size(); ++v) {
    const Eigen::Vector2d p = chart.positions[v].head<2>();
    start[v] = 1.8 * (turn * p) + Eigen::Vector2d(0.02 * hash_unit(7 * v), 0.02 * hash_unit(7 * v + 1));
  }
  RunContext run;
  std::vector<double> energies;
  auto uv =
      arap_from(chart, start, {.iterations = 2000, .tolerance = 0.0, .preserve_area = false}, run, &energies);
  ASSERT_TRUE(uv) << uv.error().message;
  EXPECT_GT(energies.front(), 0.1);
  EXPECT_LT(edge_length_error(chart, uv->uv), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv->uv), 1.0, 1e-6);
  EXPECT_EQ(uv->iterations + 1, static_cast<int>(energies.size()));
}

TEST(Arap, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  const ChartUv uv = run_arap(chart, {.preserve_area = false});
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

TEST(Arap, EnergyDecreasesMonotonically) {
  const Chart chart = to_chart(fixtures::hemisphere(12, 32));
  RunContext run;
  auto start = lscm(chart, {}, run);
  ASSERT_TRUE(start);
  std::vector<double> energies;
  auto uv = arap_from(chart, start->uv, {.iterations = 30, .tolerance = 0.0}, run, &energies);
  ASSERT_TRUE(uv) << uv.error().message;
  ASSERT_EQ(energies.size(), 31u);
  for (std::size_t i = 1; i < energies.size(); ++i)
    EXPECT_LE(energies[i], energies[i - 1] * (1.0 + 1e-12)) << "iteration " << i;
  EXPECT_LT(energies.back(), 0.98 * energies.front());  // the iterations do real work from LSCM's start
  EXPECT_DOUBLE_EQ(uv->residual, energies.back());
}

TEST(Arap, HalvesLscmsAreaDistortionOnAHemisphere) {
  const Chart chart = to_chart(fixtures::hemisphere(16, 40));
  RunContext run;
  auto conformal = lscm(chart, {}, run);
  ASSERT_TRUE(conformal);
  const ChartUv rigid = run_arap(chart);
  const double lscm_area = mean_abs_log_area_ratio(chart, conformal->uv);
  const double arap_area = mean_abs_log_area_ratio(chart, rigid.uv);
  std::printf("mean |ln area ratio|: lscm %.4f, arap %.4f (%d iterations)\n", lscm_area, arap_area,
              rigid.iterations);
  EXPECT_LE(arap_area, 0.5 * lscm_area);
  int flipped = 0;
  for (const Triangle& t : chart.triangles) flipped += signed_area(rigid.uv, t) <= 0.0;
  EXPECT_EQ(flipped, 0);
}

TEST(Arap, StopsAtTheToleranceAndCountsIterations) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv few = run_arap(chart, {.iterations = 3, .tolerance = 0.0});
  EXPECT_EQ(few.iterations, 3);
  const ChartUv loose = run_arap(chart, {.iterations = 200, .tolerance = 1e-2});
  EXPECT_GE(loose.iterations, 1);
  EXPECT_LT(loose.iterations, 200);
  const ChartUv none = run_arap(chart, {.iterations = 0});
  EXPECT_EQ(none.iterations, 0);
  EXPECT_GT(none.residual, few.residual);
}

TEST(Arap, PreserveAreaMatches3DArea) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv uv = run_arap(chart);
  double a2 = 0.0, a3 = 0.0;
  for (const Triangle& t : chart.triangles) a2 += std::abs(signed_area(uv.uv, t)), a3 += area3(chart, t);
  EXPECT_NEAR(a2, a3, 1e-9 * a3);
}

TEST(Arap, IsDeterministic) {
  const Chart chart = to_chart(fixtures::hemisphere(10, 24));
  const ChartUv a = run_arap(chart), b = run_arap(chart);
  ASSERT_EQ(a.uv.size(), b.uv.size());
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);
}

TEST(Arap, RejectsBadInput) {
  RunContext run;
  auto r = arap(Chart{}, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  const Chart chart = to_chart(fixtures::grid_plane(3, 3));
  r = arap(chart, {.iterations = -1}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  r = arap_from(chart, std::vector<Eigen::Vector2d>(2), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  std::vector<Eigen::Vector2d> nan(chart.positions.size(), Eigen::Vector2d::Zero());
  nan[1].x() = std::numeric_limits<double>::quiet_NaN();
  r = arap_from(chart, nan, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
}

TEST(Arap, HonoursCancellationInsideTheLoop) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  int calls = 0;
  // Cancel from the progress callback of the second iteration: only the loop's own check can catch it.
  RunContext run(cancel, [&](std::string_view stage, double) {
    if (stage == "arap" && ++calls == 2) cancel->store(true);
  });
  auto r = arap(chart, {.iterations = 50, .tolerance = 0.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
  EXPECT_EQ(calls, 2);
}

// A real scan with one boundary loop: no flip and at most half of LSCM's area distortion.
TEST(Arap, ScannedDiscBeatsLscmOnArea) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  const std::optional<Chart> chart = corpus_disc("scans/spot_head_open.glb");
  ASSERT_TRUE(chart) << "spot_head_open should be one disc";
  RunContext run;
  auto conformal = lscm(*chart, {}, run);
  ASSERT_TRUE(conformal) << conformal.error().message;
  auto mapped = arap(*chart, {}, run);
  ASSERT_TRUE(mapped) << mapped.error().message;
  const double lscm_area = mean_abs_log_area_ratio(*chart, conformal->uv);
  const double area = mean_abs_log_area_ratio(*chart, mapped->uv);
  int lscm_flips = 0, method_flips = 0;
  for (const Triangle& t : chart->triangles)
    lscm_flips += !(signed_area(conformal->uv, t) > 0.0), method_flips += !(signed_area(mapped->uv, t) > 0.0);
  std::printf(
      "spot_head_open (%zu triangles): lscm area %.4f flips %d; arap area %.4f flips %d, %d iterations\n",
      chart->triangles.size(), lscm_area, lscm_flips, area, method_flips, mapped->iterations);
  EXPECT_LE(area, 0.5 * lscm_area);
  EXPECT_LE(method_flips, lscm_flips);
}

TEST(Arap, SingleTriangleComesOutIsometric) {
  Chart chart;
  chart.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  chart.triangles = {{0, 1, 2}};
  const ChartUv uv = run_arap(chart, {.iterations = 100, .tolerance = 0.0, .preserve_area = false});
  ASSERT_EQ(uv.uv.size(), 3u);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_GT(signed_area(uv.uv, chart.triangles[0]), 0.0);
}

TEST(Arap, NeedleTrianglesStayFinite) {
  TriangleMesh mesh = fixtures::grid_plane(6, 6);
  const std::size_t n = mesh.positions.size();
  mesh.positions.push_back((mesh.positions[0] + mesh.positions[1]) / 2);  // on the boundary edge 0-1
  mesh.triangles.push_back({0, static_cast<VertexIndex>(n), 1});          // zero area
  const ChartUv uv = run_arap(to_chart(mesh));
  ASSERT_EQ(uv.uv.size(), mesh.positions.size());
  for (const Eigen::Vector2d& p : uv.uv) EXPECT_TRUE(p.allFinite());
}

// Not run by default: timing of a ~1M-triangle disc (run with --gtest_also_run_disabled_tests).
TEST(Arap, DISABLED_MillionTriangleDisc) {
  TriangleMesh mesh = fixtures::grid_plane(700, 700);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) mesh.positions[v].z() = 0.0003 * hash_unit(v);
  const Chart chart = to_chart(mesh);
  RunContext run;
  const auto t0 = std::chrono::steady_clock::now();
  auto start = lscm(chart, {}, run);
  ASSERT_TRUE(start) << start.error().message;
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<double> energies;
  auto uv = arap_from(chart, start->uv, {.iterations = 5, .tolerance = 0.0}, run, &energies);
  ASSERT_TRUE(uv) << uv.error().message;
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("%zu triangles: lscm %.2f s, %d ARAP iterations %.2f s, energy %.4g -> %.4g\n",
              chart.triangles.size(), std::chrono::duration<double>(t1 - t0).count(), uv->iterations,
              std::chrono::duration<double>(t2 - t1).count(), energies.front(), energies.back());
  EXPECT_EQ(uv->iterations, 5);
}

}  // namespace
}  // namespace unfold
