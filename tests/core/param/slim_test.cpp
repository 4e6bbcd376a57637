// SLIM against invariants that could fail: the energy never rises, no triangle ever flips (on a noisy
// hemisphere and on a spiky disc where LSCM folds over itself), planar and developable charts unroll
// isometrically, and a hemisphere's area distortion is at most half of LSCM's.
#include "param/slim.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "io/scene.h"
#include "mesh/topology.h"
#include "param/lscm.h"
#include "param/tutte.h"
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


int flips(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  int n = 0;
  for (const Triangle& t : c.triangles) n += !(signed_area(uv, t) > 0.0);
  return n;
}

//! Pairs of boundary edges (sharing no vertex) that cross in UV. With no flip and a simple boundary, a disc's
//! map is globally injective: 0 here and 0 flips mean 0 overlaps.
int boundary_crossings(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  std::map<std::pair<VertexIndex, VertexIndex>, int> uses;
  for (const Triangle& t : c.triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<std::pair<VertexIndex, VertexIndex>> boundary;
  for (const auto& [edge, count] : uses)
    if (count == 1) boundary.push_back(edge);
  auto cross = [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
    return x.x() * y.y() - x.y() * y.x();
  };
  // Segments a + t (b - a) and p + s (q - p) cross when both t and s lie strictly inside (0, 1); parallel
  // segments count when they lie on one line and their projections overlap.
  auto crosses = [&](VertexIndex a, VertexIndex b, VertexIndex p, VertexIndex q) {
    const Eigen::Vector2d r = uv[b] - uv[a], d = uv[q] - uv[p], w = uv[p] - uv[a];
    const double tol = 1e-9 * (r.norm() + d.norm());
    const double denom = cross(r, d);
    if (std::abs(denom) <= 1e-12 * r.norm() * d.norm()) {
      if (std::abs(cross(r, w)) > tol * r.norm()) return false;  // parallel, apart
      const double s0 = w.dot(r) / r.squaredNorm(), s1 = (uv[q] - uv[a]).dot(r) / r.squaredNorm();
      return std::max(s0, s1) > 1e-9 && std::min(s0, s1) < 1.0 - 1e-9;
    }
    const double t = cross(w, d) / denom, u = cross(w, r) / denom;
    return t > 1e-9 && t < 1.0 - 1e-9 && u > 1e-9 && u < 1.0 - 1e-9;
  };
  int crossings = 0;
  for (std::size_t i = 0; i < boundary.size(); ++i)
    for (std::size_t j = i + 1; j < boundary.size(); ++j) {
      const auto [a, b] = boundary[i];
      const auto [p, q] = boundary[j];
      if (a == p || a == q || b == p || b == q) continue;
      crossings += crosses(a, b, p, q);
    }
  return crossings;
}

//! The unit hemisphere with every vertex off the equator pushed along its radius by up to 4 %.
TriangleMesh noisy_hemisphere(int rings, int segments) {
  TriangleMesh mesh = fixtures::hemisphere(rings, segments);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (mesh.positions[v].z() > 1e-9) mesh.positions[v] *= 1.0 + 0.04 * hash_unit(v);
  return mesh;
}

//! A flat n x n grid on the unit square with tall spikes (height `height`) on a lattice of interior vertices.
TriangleMesh spiky_disc(int n, int every, double height) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  for (int j = 1; j < n; ++j)
    for (int i = 1; i < n; ++i)
      if (i % every == every / 2 && j % every == every / 2) mesh.positions[j * (n + 1) + i].z() = height;
  return mesh;
}

ChartUv run_slim(const Chart& chart, SlimOptions options = {}, std::vector<double>* energies = nullptr) {
  RunContext run;
  auto start = tutte(chart, {}, run);
  EXPECT_TRUE(start.has_value()) << (start ? "" : start.error().message);
  if (!start) return {};
  auto uv = slim_from(chart, start->uv, options, run, energies);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

void expect_never_increases(const std::vector<double>& energies) {
  for (std::size_t i = 1; i < energies.size(); ++i)
    EXPECT_LE(energies[i], energies[i - 1]) << "iteration " << i;
}

TEST(Slim, PlanarPatchUnrollsToItself) {
  const Chart chart = to_chart(jittered_plane(12, 8));
  std::vector<double> energies;
  const ChartUv uv =
      run_slim(chart, {.iterations = 500, .tolerance = 0.0, .preserve_area = false}, &energies);
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  expect_never_increases(energies);
  EXPECT_EQ(flips(chart, uv.uv), 0);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_LT(uv.residual, 1e-9);
}

TEST(Slim, CylinderPatchUnrollsIsometrically) {
  const Chart chart = to_chart(fixtures::cylinder_patch(24, 10, 1.0, 2.5, 1.5));
  const ChartUv uv = run_slim(chart, {.iterations = 500, .tolerance = 0.0, .preserve_area = false});
  EXPECT_EQ(flips(chart, uv.uv), 0);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_NEAR(l2_stretch(chart, uv.uv), 1.0, 1e-6);
}

TEST(Slim, NoisyHemisphereEnergyNeverIncreasesAndNothingFlips) {
  const Chart chart = to_chart(noisy_hemisphere(14, 36));
  std::vector<double> energies;
  const ChartUv uv = run_slim(chart, {.iterations = 40, .tolerance = 0.0}, &energies);
  ASSERT_GE(energies.size(), 2u);
  expect_never_increases(energies);
  EXPECT_LT(energies.back(), energies.front());
  EXPECT_GE(energies.back(), 4.0);  // the symmetric Dirichlet energy per area is at least 4
  EXPECT_EQ(flips(chart, uv.uv), 0);
  EXPECT_EQ(boundary_crossings(chart, uv.uv), 0);
}

TEST(Slim, SpikyDiscHasNoFlipWhereLscmFolds) {
  const Chart chart = to_chart(spiky_disc(40, 3, 2.0));
  RunContext run;
  auto conformal = lscm(chart, {}, run);
  ASSERT_TRUE(conformal);
  EXPECT_GT(flips(chart, conformal->uv), 0) << "the fixture should make LSCM fold";
  std::vector<double> energies;
  const ChartUv uv = run_slim(chart, {.iterations = 30}, &energies);
  expect_never_increases(energies);
  EXPECT_EQ(flips(chart, uv.uv), 0);
  EXPECT_EQ(boundary_crossings(chart, uv.uv), 0);  // so no overlap either
  std::printf("spiky disc: lscm flips %d, slim flips %d, energy %.4g -> %.4g in %d iterations\n",
              flips(chart, conformal->uv), flips(chart, uv.uv), energies.front(), energies.back(),
              uv.iterations);
}

TEST(Slim, BoundaryCrossingCheckSeesAFold) {  // the overlap check above must be able to fail
  const Chart chart = to_chart(fixtures::grid_plane(4, 4));
  std::vector<Eigen::Vector2d> uv(chart.positions.size());
  for (std::size_t v = 0; v < uv.size(); ++v) uv[v] = chart.positions[v].head<2>();
  EXPECT_EQ(boundary_crossings(chart, uv), 0);
  uv[0] = Eigen::Vector2d(2.0, 0.5);  // the corner dragged across the opposite side
  EXPECT_GT(boundary_crossings(chart, uv), 0);
}

TEST(Slim, HalvesLscmsAreaDistortionOnAHemisphere) {
  const Chart chart = to_chart(fixtures::hemisphere(16, 40));
  RunContext run;
  auto conformal = lscm(chart, {}, run);
  ASSERT_TRUE(conformal);
  const ChartUv mapped = run_slim(chart);
  const double lscm_area = mean_abs_log_area_ratio(chart, conformal->uv);
  const double slim_area = mean_abs_log_area_ratio(chart, mapped.uv);
  std::printf("mean |ln area ratio|: lscm %.4f, slim %.4f (%d iterations)\n", lscm_area, slim_area,
              mapped.iterations);
  EXPECT_LE(slim_area, 0.5 * lscm_area);
  EXPECT_EQ(flips(chart, mapped.uv), 0);
}

TEST(Slim, EntryPointStartsFromTutte) {
  const Chart chart = to_chart(noisy_hemisphere(8, 20));
  RunContext run;
  auto direct = slim(chart, {.iterations = 5}, run);
  ASSERT_TRUE(direct) << direct.error().message;
  const ChartUv via = run_slim(chart, {.iterations = 5});
  ASSERT_EQ(direct->uv.size(), via.uv.size());
  for (std::size_t i = 0; i < via.uv.size(); ++i) EXPECT_EQ(direct->uv[i], via.uv[i]);
  EXPECT_EQ(direct->iterations, via.iterations);
  EXPECT_GE(direct->residual, 0.0);
  double a2 = 0.0, a3 = 0.0;
  for (const Triangle& t : chart.triangles) a2 += std::abs(signed_area(direct->uv, t)), a3 += area3(chart, t);
  EXPECT_NEAR(a2, a3, 1e-9 * a3);  // preserve_area
}

TEST(Slim, RejectsAFlippedStartAndBadInput) {
  const Chart chart = to_chart(fixtures::grid_plane(4, 4));
  RunContext run;
  std::vector<Eigen::Vector2d> mirrored(chart.positions.size());
  for (std::size_t v = 0; v < mirrored.size(); ++v)
    mirrored[v] = {-chart.positions[v].x(), chart.positions[v].y()};
  auto r = slim_from(chart, mirrored, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  r = slim(Chart{}, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  r = slim(chart, {.tolerance = -1.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
}

TEST(Slim, HonoursCancellationInsideTheLoop) {
  const Chart chart = to_chart(noisy_hemisphere(8, 20));
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  int calls = 0;
  RunContext run(cancel, [&](std::string_view stage, double) {
    if (stage == "slim" && ++calls == 2) cancel->store(true);
  });
  auto r = slim(chart, {.iterations = 50, .tolerance = 0.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
  EXPECT_EQ(calls, 2);
}

// A real scan with one boundary loop: no flip and at most half of LSCM's area distortion.
TEST(Slim, ScannedDiscBeatsLscmOnArea) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  const std::optional<Chart> chart = corpus_disc("scans/spot_head_open.glb");
  ASSERT_TRUE(chart) << "spot_head_open should be one disc";
  RunContext run;
  auto conformal = lscm(*chart, {}, run);
  ASSERT_TRUE(conformal) << conformal.error().message;
  auto mapped = slim(*chart, {}, run);
  ASSERT_TRUE(mapped) << mapped.error().message;
  const double lscm_area = mean_abs_log_area_ratio(*chart, conformal->uv);
  const double area = mean_abs_log_area_ratio(*chart, mapped->uv);
  int lscm_flips = 0, method_flips = 0;
  for (const Triangle& t : chart->triangles)
    lscm_flips += !(signed_area(conformal->uv, t) > 0.0), method_flips += !(signed_area(mapped->uv, t) > 0.0);
  std::printf(
      "spot_head_open (%zu triangles): lscm area %.4f flips %d; slim area %.4f flips %d, %d iterations\n",
      chart->triangles.size(), lscm_area, lscm_flips, area, method_flips, mapped->iterations);
  EXPECT_LE(area, 0.5 * lscm_area);
  EXPECT_EQ(method_flips, 0);
  EXPECT_EQ(boundary_crossings(*chart, mapped->uv), 0);
}

TEST(Slim, SingleTriangleComesOutIsometric) {
  Chart chart;
  chart.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  chart.triangles = {{0, 1, 2}};
  const ChartUv uv = run_slim(chart, {.iterations = 100, .tolerance = 0.0, .preserve_area = false});
  ASSERT_EQ(uv.uv.size(), 3u);
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
  EXPECT_GT(signed_area(uv.uv, chart.triangles[0]), 0.0);
}

TEST(Slim, NeedleTrianglesStayFinite) {
  TriangleMesh mesh = fixtures::grid_plane(6, 6);
  const std::size_t n = mesh.positions.size();
  mesh.positions.push_back((mesh.positions[0] + mesh.positions[1]) / 2);  // on the boundary edge 0-1
  mesh.triangles.push_back({0, static_cast<VertexIndex>(n), 1});          // zero area
  const ChartUv uv = run_slim(to_chart(mesh));
  ASSERT_EQ(uv.uv.size(), mesh.positions.size());
  for (const Eigen::Vector2d& p : uv.uv) EXPECT_TRUE(p.allFinite());
  EXPECT_EQ(flips(to_chart(mesh), uv.uv), 0);
}

// Not run by default: timing of a ~1M-triangle disc (run with --gtest_also_run_disabled_tests).
TEST(Slim, DISABLED_MillionTriangleDisc) {
  TriangleMesh mesh = fixtures::grid_plane(700, 700);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) mesh.positions[v].z() = 0.0003 * hash_unit(v);
  const Chart chart = to_chart(mesh);
  RunContext run;
  const auto t0 = std::chrono::steady_clock::now();
  auto start = tutte(chart, {}, run);
  ASSERT_TRUE(start) << start.error().message;
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<double> energies;
  auto uv = slim_from(chart, start->uv, {.iterations = 5, .tolerance = 0.0}, run, &energies);
  ASSERT_TRUE(uv) << uv.error().message;
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("%zu triangles: tutte %.2f s, %d SLIM iterations %.2f s, energy %.5g -> %.5g, flips %d\n",
              chart.triangles.size(), std::chrono::duration<double>(t1 - t0).count(), uv->iterations,
              std::chrono::duration<double>(t2 - t1).count(), energies.front(), energies.back(),
              flips(chart, uv->uv));
  EXPECT_EQ(flips(chart, uv->uv), 0);
}

}  // namespace
}  // namespace unfold
