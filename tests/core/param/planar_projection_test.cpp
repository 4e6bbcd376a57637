// Planar charts laid flat by projection: exact lengths, counter-clockwise triangles, and nothing for charts
// that bend.
#include "param/planar_projection.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/fixtures.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using test_meshes::signed_area;
using test_meshes::to_chart;

TEST(PlanarProjection, TiltedPlaneKeepsEveryLengthAndWinding) {
  Chart chart = to_chart(fixtures::grid_plane(7, 5, 2.0, 1.0));
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  for (Eigen::Vector3d& p : chart.positions) p = turn * p + Eigen::Vector3d(5, -3, 2);
  ASSERT_TRUE(is_planar(chart));
  const auto uv = project_planar(chart);
  ASSERT_TRUE(uv.has_value());
  ASSERT_EQ(uv->uv.size(), chart.positions.size());
  for (const Triangle& t : chart.triangles) {
    EXPECT_GT(signed_area(uv->uv, t), 0.0);
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = t[k], b = t[(k + 1) % 3];
      EXPECT_NEAR((uv->uv[a] - uv->uv[b]).norm(), (chart.positions[a] - chart.positions[b]).norm(), 1e-12);
    }
  }
}

TEST(PlanarProjection, WindingFollowsTheTriangles) {
  Chart chart = to_chart(fixtures::grid_plane(3, 3));
  for (Triangle& t : chart.triangles) std::swap(t[1], t[2]);  // now clockwise seen from +z
  const auto uv = project_planar(chart);
  ASSERT_TRUE(uv.has_value());
  for (const Triangle& t : chart.triangles) EXPECT_GT(signed_area(uv->uv, t), 0.0);
}

TEST(PlanarProjection, BentChartsAreNotPlanar) {
  Chart bent = to_chart(fixtures::cylinder_patch(8, 4, 1.0, 0.5, 1.0));
  EXPECT_FALSE(is_planar(bent));
  EXPECT_FALSE(project_planar(bent).has_value());
  // A tilt of a degree is not planar at the default tolerance, but is at two degrees.
  Chart tilted = to_chart(fixtures::grid_plane(2, 1, 2.0, 1.0));
  for (Eigen::Vector3d& p : tilted.positions)
    if (p.x() > 1.5) p.z() = std::tan(2.0 * std::numbers::pi / 180.0) * (p.x() - 1.0);
  EXPECT_FALSE(is_planar(tilted));
  EXPECT_TRUE(is_planar(tilted, 2.5));
  Chart empty;
  EXPECT_FALSE(is_planar(empty));
}

}  // namespace
}  // namespace unfold
