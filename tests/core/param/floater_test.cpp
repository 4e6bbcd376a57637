// Floater's mean-value map: positive weights whatever the triangles, linear precision (a planar patch with
// its own boundary maps to itself), the boundary exactly on the shape, and no flip on noisy, folded, spiky
// discs.
#include "param/floater.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "metrics/metrics.h"
#include "param/chart_util.h"
#include "param/fixed_boundary.h"
#include "param/tutte.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;

ChartUv run_floater(const Chart& chart, FloaterOptions options = {}) {
  RunContext run;
  auto uv = floater(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

TEST(Floater, WeightsArePositiveAndFiniteEvenOnNeedles) {
  TriangleMesh mesh = jittered_grid(20, 0.95, 0.0);
  mesh.positions[30] = mesh.positions[31];  // two interior vertices on top of each other
  for (const auto& w : param_detail::floater_weights(to_chart(mesh))) {
    EXPECT_GT(w.weight, 0.0);
    EXPECT_TRUE(std::isfinite(w.weight));
  }
}

// Mean-value coordinates reproduce linear functions: with the boundary at its true planar positions, every
// interior vertex lands on its own position (irregular triangles, none folded).
TEST(Floater, PlanarPatchWithItsOwnBoundaryMapsToItself) {
  const Chart chart = to_chart(jittered_grid(25, 0.2, 0.0));
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  ASSERT_TRUE(loop);
  std::vector<Eigen::Vector2d> boundary;
  for (VertexIndex v : *loop) boundary.push_back(chart.positions[v].head<2>());
  RunContext run;
  auto uv = param_detail::solve_fixed_boundary(chart, *loop, boundary, param_detail::floater_weights(chart),
                                               param_detail::WeightSymmetry::general, "floater", run);
  ASSERT_TRUE(uv) << uv.error().message;
  double worst = 0.0;
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    worst = std::max(worst, (uv->uv[v] - chart.positions[v].head<2>()).norm());
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(uv->residual, 1e-13);
  // Uniform weights do not have that property: the test can tell the two apart.
  auto uniform =
      param_detail::solve_fixed_boundary(chart, *loop, boundary, param_detail::tutte_weights(chart),
                                         param_detail::WeightSymmetry::symmetric, "tutte", run);
  ASSERT_TRUE(uniform);
  double moved = 0.0;
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    moved = std::max(moved, (uniform->uv[v] - chart.positions[v].head<2>()).norm());
  EXPECT_GT(moved, 1e-3);
}

TEST(Floater, NoFlipOnNoisyFoldedAndSpikyDiscs) {
  const TriangleMesh meshes[] = {jittered_grid(40, 0.9, 0.5), jittered_hemisphere(20, 48, 0.08),
                                 spiky_disc(40, 7, 10.0), spiky_disc(31, 3, 50.0)};
  for (const TriangleMesh& mesh : meshes)
    for (BoundaryShape shape : {BoundaryShape::circle, BoundaryShape::square}) {
      const Chart chart = to_chart(mesh);
      const ChartUv uv = run_floater(chart, {.boundary = shape});
      ASSERT_EQ(uv.uv.size(), chart.positions.size());
      EXPECT_EQ(count_flipped(chart, uv.uv), 0) << chart.triangles.size() << " triangles";
      const ChartGate gate = check_chart(chart.positions, chart.triangles, uv.uv);  // the pipeline's own gate
      EXPECT_EQ(gate.flipped, 0u);
      EXPECT_FALSE(gate.self_overlap);
      EXPECT_LT(uv.residual, 1e-10);
    }
}

TEST(Floater, BoundaryIsOnTheShape) {
  const Chart chart = to_chart(jittered_hemisphere(9, 37, 0.05));
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  ASSERT_TRUE(loop);
  const ChartUv circle = run_floater(chart, {.boundary = BoundaryShape::circle, .preserve_area = false});
  for (VertexIndex v : *loop) EXPECT_NEAR(circle.uv[v].norm(), 1.0, 1e-12);
  const ChartUv square = run_floater(chart, {.boundary = BoundaryShape::square, .preserve_area = false});
  for (VertexIndex v : *loop) {
    const Eigen::Vector2d p = square.uv[v];
    const double to_side =
        std::min({std::abs(p.x()), std::abs(p.x() - 1), std::abs(p.y()), std::abs(p.y() - 1)});
    EXPECT_LT(to_side, 1e-12) << p.transpose();
  }
}

// On a smooth disc, mean-value weights distort angles less than uniform ones.
TEST(Floater, LessStretchThanTutteOnAnIrregularPlane) {
  const Chart chart = to_chart(jittered_grid(30, 0.2, 0.0));
  RunContext run;
  auto t = tutte(chart, {}, run);
  ASSERT_TRUE(t);
  const ChartUv f = run_floater(chart);
  EXPECT_LT(l2_stretch(chart, f.uv), l2_stretch(chart, t->uv));
}

TEST(Floater, RejectsNonDiscChartsAndHonoursCancellation) {
  RunContext run;
  auto r = floater(to_chart(fixtures::uv_sphere(6, 10)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  RunContext cancelled;
  cancelled.cancel();
  r = floater(to_chart(fixtures::grid_plane(4, 4)), {}, cancelled);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(Floater, SingleTriangleAndDeterminism) {
  Chart one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 3, 0}};
  one.triangles = {{0, 1, 2}};
  EXPECT_GT(signed_area(run_floater(one).uv, one.triangles[0]), 0.0);
  const Chart chart = to_chart(spiky_disc(15, 4, 3.0));
  const ChartUv a = run_floater(chart), b = run_floater(chart);
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);
}

TEST(Floater, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(fixtures::grid_plane(708, 708));
  const auto start = std::chrono::steady_clock::now();
  const ChartUv uv = run_floater(chart);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("floater: %zu triangles: %.2f s, residual %.3g\n", chart.triangles.size(), seconds,
              uv.residual);
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
}

}  // namespace
}  // namespace unfold
