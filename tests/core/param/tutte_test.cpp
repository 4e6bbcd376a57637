// Tutte's embedding: the boundary lies exactly on the circle or square in arc-length order, every interior
// vertex is the average of its neighbours, and no triangle flips on strongly jittered, folded or spiky discs.
#include "param/tutte.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <numbers>

#include "metrics/metrics.h"
#include "param/chart_util.h"
#include "param/fixed_boundary.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;

ChartUv run_tutte(const Chart& chart, TutteOptions options = {}) {
  RunContext run;
  auto uv = tutte(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

std::vector<VertexIndex> loop_of(const Chart& chart) {
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  EXPECT_TRUE(loop.has_value());
  return loop ? *loop : std::vector<VertexIndex>{};
}

//! Fraction of the loop's 3D length from loop[0] to loop[k], computed here independently.
std::vector<double> arc_fractions(const Chart& chart, const std::vector<VertexIndex>& loop) {
  std::vector<double> s(loop.size(), 0.0);
  double total = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    total += (chart.positions[loop[(k + 1) % loop.size()]] - chart.positions[loop[k]]).norm();
    if (k + 1 < loop.size()) s[k + 1] = total;
  }
  for (double& x : s) x /= total;
  return s;
}

TEST(Tutte, BoundaryIsOnTheUnitCircleInArcLengthOrder) {
  const Chart chart = to_chart(jittered_hemisphere(8, 23, 0.05));
  const ChartUv uv = run_tutte(chart, {.boundary = BoundaryShape::circle, .preserve_area = false});
  const std::vector<VertexIndex> loop = loop_of(chart);
  ASSERT_EQ(loop.size(), 23u);
  const std::vector<double> s = arc_fractions(chart, loop);
  double previous = -1.0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Eigen::Vector2d p = uv.uv[loop[k]];
    EXPECT_NEAR(p.norm(), 1.0, 1e-12);
    double angle = std::atan2(p.y(), p.x());
    if (angle < -1e-12) angle += 2 * std::numbers::pi;
    EXPECT_GT(angle, previous);
    EXPECT_NEAR(angle, 2 * std::numbers::pi * s[k], 1e-9);
    previous = angle;
  }
}

TEST(Tutte, BoundaryIsOnTheSquareInArcLengthOrder) {
  const Chart chart = to_chart(jittered_hemisphere(8, 30, 0.05));
  const ChartUv uv = run_tutte(chart, {.boundary = BoundaryShape::square, .preserve_area = false});
  const std::vector<VertexIndex> loop = loop_of(chart);
  // Perimeter parameter in [0, 4), one unit per side, counter-clockwise from (0, 0).
  double previous = -1.0;
  int corners = 0;
  for (VertexIndex v : loop) {
    const Eigen::Vector2d p = uv.uv[v];
    const bool on_x = std::abs(p.x()) < 1e-12 || std::abs(p.x() - 1) < 1e-12;
    const bool on_y = std::abs(p.y()) < 1e-12 || std::abs(p.y() - 1) < 1e-12;
    EXPECT_TRUE(on_x || on_y) << p.transpose();
    EXPECT_GE(p.minCoeff(), -1e-12);
    EXPECT_LE(p.maxCoeff(), 1 + 1e-12);
    corners += on_x && on_y;
    double t = 0.0;
    if (std::abs(p.y()) < 1e-12 && p.x() < 1 - 1e-12)
      t = p.x();
    else if (std::abs(p.x() - 1) < 1e-12 && p.y() < 1 - 1e-12)
      t = 1 + p.y();
    else if (std::abs(p.y() - 1) < 1e-12 && p.x() > 1e-12)
      t = 3 - p.x();
    else
      t = 4 - p.y();
    EXPECT_GT(t, previous);
    previous = t;
  }
  EXPECT_EQ(corners, 4);
  // Within a side, gaps are proportional to 3D edge lengths.
  for (std::size_t k = 0; k + 2 < loop.size(); ++k) {
    const Eigen::Vector2d a = uv.uv[loop[k]], b = uv.uv[loop[k + 1]], c = uv.uv[loop[k + 2]];
    const bool same_side = (std::abs(a.y()) < 1e-12 && std::abs(c.y()) < 1e-12 && std::abs(b.y()) < 1e-12);
    if (!same_side) continue;
    const double l1 = (chart.positions[loop[k + 1]] - chart.positions[loop[k]]).norm();
    const double l2 = (chart.positions[loop[k + 2]] - chart.positions[loop[k + 1]]).norm();
    EXPECT_NEAR((b - a).norm() / (c - b).norm(), l1 / l2, 1e-9);
  }
}

TEST(Tutte, InteriorVerticesAreTheAverageOfTheirNeighbours) {
  const Chart chart = to_chart(jittered_grid(9, 0.4, 0.3));
  const ChartUv uv = run_tutte(chart, {.preserve_area = false});
  std::vector<std::vector<VertexIndex>> neighbours(chart.positions.size());
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k)
      neighbours[t[k]].push_back(t[(k + 1) % 3]), neighbours[t[(k + 1) % 3]].push_back(t[k]);
  int checked = 0;
  for (VertexIndex v = 0; v < chart.positions.size(); ++v) {
    if (on_unit_square_border(fixtures::grid_plane(9, 9).positions[v])) continue;
    std::sort(neighbours[v].begin(), neighbours[v].end());
    neighbours[v].erase(std::unique(neighbours[v].begin(), neighbours[v].end()), neighbours[v].end());
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (VertexIndex w : neighbours[v]) mean += uv.uv[w];
    mean /= static_cast<double>(neighbours[v].size());
    EXPECT_LT((uv.uv[v] - mean).norm(), 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 64);
  EXPECT_LT(uv.residual, 1e-12);
}

TEST(Tutte, NoFlipOnNoisyFoldedAndSpikyDiscs) {
  const TriangleMesh meshes[] = {jittered_grid(40, 0.9, 0.5), jittered_hemisphere(20, 48, 0.08),
                                 spiky_disc(40, 7, 10.0)};
  for (const TriangleMesh& mesh : meshes)
    for (BoundaryShape shape : {BoundaryShape::circle, BoundaryShape::square}) {
      const Chart chart = to_chart(mesh);
      const ChartUv uv = run_tutte(chart, {.boundary = shape});
      ASSERT_EQ(uv.uv.size(), chart.positions.size());
      EXPECT_EQ(count_flipped(chart, uv.uv), 0) << chart.triangles.size() << " triangles";
      const ChartGate gate = check_chart(chart.positions, chart.triangles, uv.uv);  // the pipeline's own gate
      EXPECT_EQ(gate.flipped, 0u);
      EXPECT_FALSE(gate.self_overlap);
    }
}

TEST(Tutte, PreserveAreaScalesToThe3DArea) {
  const Chart chart = to_chart(jittered_hemisphere(10, 24, 0.05));
  const ChartUv uv = run_tutte(chart);
  double a2 = 0.0, a3 = 0.0;
  for (const Triangle& t : chart.triangles) a2 += signed_area(uv.uv, t), a3 += area3(chart, t);
  EXPECT_NEAR(a2, a3, 1e-9 * a3);
  // Still a circle, now of the radius that gives that area.
  const std::vector<VertexIndex> loop = loop_of(chart);
  const double r = uv.uv[loop[0]].norm();
  for (VertexIndex v : loop) EXPECT_NEAR(uv.uv[v].norm(), r, 1e-12 * r);
}

TEST(Tutte, SingleTriangleLiesOnTheShape) {
  Chart chart;
  chart.positions = {{0, 0, 0}, {1, 2, 0.5}, {-1, 1, 2}};
  chart.triangles = {{0, 1, 2}};
  for (BoundaryShape shape : {BoundaryShape::circle, BoundaryShape::square}) {
    const ChartUv uv = run_tutte(chart, {.boundary = shape, .preserve_area = false});
    ASSERT_EQ(uv.uv.size(), 3u);
    EXPECT_GT(signed_area(uv.uv, chart.triangles[0]), 0.1);
    if (shape == BoundaryShape::circle) {
      for (const Eigen::Vector2d& p : uv.uv) EXPECT_NEAR(p.norm(), 1.0, 1e-12);
    }
  }
}

TEST(Tutte, RejectsNonDiscCharts) {
  RunContext run;
  Chart empty;
  auto r = tutte(empty, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  Chart two = to_chart(fixtures::grid_plane(3, 3));
  const std::size_t n = two.positions.size();
  for (const Triangle& t : fixtures::grid_plane(3, 3).triangles) {
    two.triangles.push_back({t[0] + static_cast<VertexIndex>(n), t[1] + static_cast<VertexIndex>(n),
                             t[2] + static_cast<VertexIndex>(n)});
  }
  for (std::size_t v = 0; v < n; ++v) two.positions.push_back(two.positions[v] + Eigen::Vector3d(5, 0, 0));
  for (const Chart& chart :
       {to_chart(fixtures::cube(2)), to_chart(annulus(6)), to_chart(fixtures::torus(8, 6)), two}) {
    r = tutte(chart, {}, run);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::unprocessable);
    EXPECT_NE(r.error().message.find("not a disc"), std::string::npos) << r.error().message;
  }
}

TEST(Tutte, UnusedVertexStaysInsideAndIsDeterministic) {
  Chart chart = to_chart(jittered_grid(12, 0.5, 0.2));
  chart.positions.push_back({50, 50, 50});
  const ChartUv a = run_tutte(chart, {.preserve_area = false}),
                b = run_tutte(chart, {.preserve_area = false});
  ASSERT_EQ(a.uv.size(), chart.positions.size());
  EXPECT_LT(a.uv.back().norm(), 1.0);
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);
}

TEST(Tutte, HonoursCancellation) {
  RunContext run;
  run.cancel();
  auto r = tutte(to_chart(fixtures::grid_plane(4, 4)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

// Not run by default: timing of a ~1M-triangle disc (run with --gtest_also_run_disabled_tests).
TEST(Tutte, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(fixtures::grid_plane(708, 708));
  const auto start = std::chrono::steady_clock::now();
  const ChartUv uv = run_tutte(chart);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("tutte: %zu triangles: %.2f s, residual %.3g\n", chart.triangles.size(), seconds, uv.residual);
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
}

}  // namespace
}  // namespace unfold
