// Planar charts through the atlas builder: projected instead of unfolded, coplanar pieces joined, and a
// joined chart's cut invisible in the texture (both sides on the same UVs); developable pieces joined and
// unrolled.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "pipeline/atlas_builder.h"
#include "pool/thread_pool.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

PrimitiveAtlas atlas_of(const TriangleMesh& mesh, Executor* executor = nullptr, JobOptions options = {}) {
  RunContext run;
  run.set_executor(executor);
  StageTimes times;
  auto atlas = build_atlas(mesh, options, run, times);
  EXPECT_TRUE(atlas) << (atlas ? "" : atlas.error().message);
  return atlas ? std::move(*atlas) : PrimitiveAtlas{};
}

// How many mesh vertices have corners with different UVs (seams pass through them).
std::size_t vertices_on_seams(const TriangleMesh& mesh, const PrimitiveAtlas& atlas) {
  std::map<VertexIndex, Eigen::Vector2d> first;
  std::map<VertexIndex, bool> split;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex v = mesh.triangles[t][k];
      const Eigen::Vector2d& uv = atlas.uv.corner_uv[3 * t + k];
      auto [it, added] = first.try_emplace(v, uv);
      if (!added && it->second != uv) split[v] = true;
    }
  return split.size();
}

TEST(PlanarCharts, FlatRingIsOneChartWithNoVisibleSeam) {
  const TriangleMesh ring = fixtures::flat_ring(12, 4);
  const PrimitiveAtlas atlas = atlas_of(ring);
  ASSERT_EQ(atlas.uv.corner_uv.size(), 3 * ring.triangles.size());
  EXPECT_EQ(atlas.gate.charts_final, 1u);
  EXPECT_EQ(atlas.gate.planar, 1u);
  EXPECT_EQ(vertices_on_seams(ring, atlas), 0u);
  // Projected exactly: every UV edge is the 3D edge at one common scale, and winds one way.
  const double scale = (atlas.uv.corner_uv[1] - atlas.uv.corner_uv[0]).norm() /
                       (ring.positions[ring.triangles[0][1]] - ring.positions[ring.triangles[0][0]]).norm();
  for (std::size_t t = 0; t < ring.triangles.size(); ++t) {
    const Eigen::Vector2d a = atlas.uv.corner_uv[3 * t + 1] - atlas.uv.corner_uv[3 * t];
    const Eigen::Vector2d b = atlas.uv.corner_uv[3 * t + 2] - atlas.uv.corner_uv[3 * t];
    EXPECT_LT(a.x() * b.y() - a.y() * b.x(), 0.0) << t;  // v points down the image: CCW turns clockwise
    for (int k = 0; k < 3; ++k) {
      const double uv = (atlas.uv.corner_uv[3 * t + (k + 1) % 3] - atlas.uv.corner_uv[3 * t + k]).norm();
      const double xyz =
          (ring.positions[ring.triangles[t][(k + 1) % 3]] - ring.positions[ring.triangles[t][k]]).norm();
      EXPECT_NEAR(uv, scale * xyz, 1e-6) << t;  // corner UVs are rounded to floats
    }
  }
}

TEST(PlanarCharts, CubeSidesAreProjected) {
  const PrimitiveAtlas atlas = atlas_of(fixtures::cube(3));
  EXPECT_EQ(atlas.gate.charts_final, 6u);
  EXPECT_EQ(atlas.gate.planar, 6u);
}

TEST(PlanarCharts, CurvedChartsAreUnfoldedByTheMethod) {
  const PrimitiveAtlas atlas = atlas_of(fixtures::hemisphere(12, 24));
  EXPECT_EQ(atlas.gate.planar, 0u);
}

// UV area of the atlas in the unit square (its packing efficiency).
double uv_area(const PrimitiveAtlas& atlas) {
  double area = 0.0;
  for (std::size_t t = 0; 3 * t + 2 < atlas.uv.corner_uv.size(); ++t) {
    const Eigen::Vector2d a = atlas.uv.corner_uv[3 * t + 1] - atlas.uv.corner_uv[3 * t];
    const Eigen::Vector2d b = atlas.uv.corner_uv[3 * t + 2] - atlas.uv.corner_uv[3 * t];
    area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

// A square plate 2 x 2 x 0.1: its two sides hold 45% of the area each, and side by side they would fill at
// most half of the square (plus the thin walls). Halved, they stack into 1.5 x 1.5 sides' worth.
TEST(PlanarCharts, APlatesTwoSidesAreHalvedWhenTheyPackTighter) {
  TriangleMesh plate = fixtures::cube(4);
  for (Eigen::Vector3d& p : plate.positions) p.z() *= 0.05;
  const PrimitiveAtlas atlas = atlas_of(plate);
  EXPECT_EQ(atlas.gate.halved, 2u);
  EXPECT_EQ(atlas.gate.charts_final, 8u);
  EXPECT_GT(uv_area(atlas), 0.62);
  // A cube's sides hold a sixth each: nothing to halve.
  EXPECT_EQ(atlas_of(fixtures::cube(4)).gate.halved, 0u);
}

// 172 degrees of a cylinder, cut by growth's normal bound, is joined back (developable) and unrolled as one
// chart: every UV edge is its 3D edge at one common scale.
TEST(PlanarCharts, DevelopableSurfaceUnrollsAsOneIsometricChart) {
  const TriangleMesh arc = fixtures::cylinder_patch(48, 8, 1.0, 3.0, 2.0);
  const PrimitiveAtlas atlas = atlas_of(arc);
  EXPECT_EQ(atlas.gate.charts_final, 1u);
  EXPECT_GE(atlas.gate.flat_joined, 1u);
  EXPECT_EQ(atlas.gate.charts_segmented, 1u);
  EXPECT_EQ(vertices_on_seams(arc, atlas), 0u);
  const auto length = [&](std::size_t t, int k, bool uv) {
    const int l = (k + 1) % 3;
    return uv ? (atlas.uv.corner_uv[3 * t + l] - atlas.uv.corner_uv[3 * t + k]).norm()
              : (arc.positions[arc.triangles[t][l]] - arc.positions[arc.triangles[t][k]]).norm();
  };
  const double scale = length(0, 0, true) / length(0, 0, false);
  for (std::size_t t = 0; t < arc.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(length(t, k, true), scale * length(t, k, false), 1e-5) << t;
  // A method that fixes the boundary to a circle keeps the pieces: it would bend the joined strip round.
  JobOptions tutte;
  tutte.method = TutteOptions{};
  const PrimitiveAtlas pieces = atlas_of(arc, nullptr, tutte);
  EXPECT_GE(pieces.gate.charts_final, 2u);
  EXPECT_EQ(pieces.gate.flat_joined, 0u);
}

// With threads, the layouts with and without halves are packed at once: the same atlas comes out.
TEST(PlanarCharts, HalvedPlateIsTheSameOnAnyNumberOfThreads) {
  TriangleMesh plate = fixtures::cube(4);
  for (Eigen::Vector3d& p : plate.positions) p.z() *= 0.05;
  const PrimitiveAtlas serial = atlas_of(plate);
  ASSERT_EQ(serial.gate.halved, 2u);
  for (std::size_t threads : {2u, 4u}) {
    ThreadPool pool(threads);
    const PrimitiveAtlas threaded = atlas_of(plate, &pool);
    EXPECT_EQ(threaded.gate.charts_final, serial.gate.charts_final) << threads;
    EXPECT_TRUE(threaded.uv.corner_uv == serial.uv.corner_uv) << threads << " threads";
  }
}

}  // namespace
}  // namespace unfold
