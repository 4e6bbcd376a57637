// Harmonic (cotangent) map: the identity on a flat regular grid with a square boundary, linear precision on
// irregular planar patches, the boundary exactly on the shape, a positive definite system even on spikes.
#include "param/harmonic.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "param/chart_util.h"
#include "param/fixed_boundary.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using namespace test_meshes;

ChartUv run_harmonic(const Chart& chart, HarmonicOptions options = {}) {
  RunContext run;
  auto uv = harmonic(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

TEST(Harmonic, FlatRegularGridWithSquareBoundaryIsTheIdentity) {
  const Chart chart = to_chart(fixtures::grid_plane(16, 16));
  const ChartUv uv = run_harmonic(chart, {.boundary = BoundaryShape::square, .preserve_area = false});
  double worst = 0.0;
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    worst = std::max(worst, (uv.uv[v] - chart.positions[v].head<2>()).norm());
  EXPECT_LT(worst, 1e-12);
  // With area preservation: the same map scaled to the 3D area (here 1: unchanged).
  const ChartUv scaled = run_harmonic(chart, {.boundary = BoundaryShape::square});
  EXPECT_NEAR(l2_stretch(chart, scaled.uv), 1.0, 1e-9);
}

TEST(Harmonic, PlanarPatchWithItsOwnBoundaryMapsToItself) {
  const Chart chart = to_chart(jittered_grid(25, 0.2, 0.0));
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  ASSERT_TRUE(loop);
  std::vector<Eigen::Vector2d> boundary;
  for (VertexIndex v : *loop) boundary.push_back(chart.positions[v].head<2>());
  RunContext run;
  auto uv = param_detail::solve_fixed_boundary(chart, *loop, boundary, param_detail::harmonic_weights(chart),
                                               param_detail::WeightSymmetry::symmetric, "harmonic", run);
  ASSERT_TRUE(uv) << uv.error().message;
  for (VertexIndex v = 0; v < chart.positions.size(); ++v)
    EXPECT_LT((uv->uv[v] - chart.positions[v].head<2>()).norm(), 1e-11);
}

TEST(Harmonic, BoundaryIsOnTheCircleAndHemisphereDoesNotFlip) {
  const Chart chart = to_chart(fixtures::hemisphere(16, 40));
  const ChartUv uv = run_harmonic(chart, {.preserve_area = false});
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  ASSERT_TRUE(loop);
  for (VertexIndex v : *loop) EXPECT_NEAR(uv.uv[v].norm(), 1.0, 1e-12);
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);  // all cotangent weights are positive there
}

// Cotangent weights go negative on spikes: the system must stay definite and the result finite (flips
// allowed).
TEST(Harmonic, SpikyDiscSolvesToFiniteUvs) {
  const Chart chart = to_chart(spiky_disc(30, 5, 20.0));
  const ChartUv uv = run_harmonic(chart);
  ASSERT_EQ(uv.uv.size(), chart.positions.size());
  for (const Eigen::Vector2d& p : uv.uv) EXPECT_TRUE(p.allFinite());
  EXPECT_LT(uv.residual, 1e-8);
}

// Closer to conformal than uniform weights on a curved disc.
TEST(Harmonic, LessStretchThanTutteOnAHemisphere) {
  const Chart chart = to_chart(fixtures::hemisphere(12, 32));
  RunContext run;
  auto t = tutte(chart, {}, run);
  ASSERT_TRUE(t);
  EXPECT_LT(l2_stretch(chart, run_harmonic(chart).uv), l2_stretch(chart, t->uv));
}

TEST(Harmonic, RejectsNonDiscChartsAndHonoursCancellation) {
  RunContext run;
  auto r = harmonic(to_chart(annulus(5)), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  RunContext cancelled;
  cancelled.cancel();
  r = harmonic(to_chart(fixtures::grid_plane(4, 4)), {}, cancelled);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(Harmonic, DISABLED_MillionTriangleDisc) {
  const Chart chart = to_chart(fixtures::grid_plane(708, 708));
  const auto start = std::chrono::steady_clock::now();
  const ChartUv uv = run_harmonic(chart);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("harmonic: %zu triangles: %.2f s, residual %.3g\n", chart.triangles.size(), seconds,
              uv.residual);
  EXPECT_EQ(count_flipped(chart, uv.uv), 0);
}

}  // namespace
}  // namespace unfold
