// The boundary smoothing pass on hand-made chart splits: the fan of a vertex that juts into the other chart
// moves there when that shortens the boundary and crosses no hard edge, and both charts stay discs.
#include "segment/smooth_boundaries.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/segment/atlas_checks.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

constexpr int kCells = 8;  // grid_plane(kCells, kCells): vertex (i, j) at index j * (kCells + 1) + i

double boundary_length(const Topology& topo, const std::vector<FaceIndex>& chart_of) {
  double length = 0.0;
  for (FaceIndex f = 0; f < topo.faces.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const FaceIndex g = topo.neighbor[f][i];
      if (g != kNone && g > f && chart_of[g] != chart_of[f])
        length += (topo.positions[topo.faces[f][i]] - topo.positions[topo.faces[f][(i + 1) % 3]]).norm();
    }
  return length;
}

//! Faces below the middle row of vertices in chart 0, the others in chart 1.
std::vector<FaceIndex> split_at_middle_row(const Topology& topo) {
  std::vector<FaceIndex> chart_of(topo.faces.size());
  for (FaceIndex f = 0; f < topo.faces.size(); ++f) {
    double y = 0.0;
    for (VertexIndex v : topo.faces[f]) y += topo.positions[v].y() / 3.0;
    chart_of[f] = y < 0.5 ? 0 : 1;
  }
  return chart_of;
}

//! Charts as atlas entries, ordered by their smallest face.
Atlas atlas_of(const std::vector<FaceIndex>& chart_of) {
  Atlas atlas;
  std::vector<std::size_t> slot;
  for (FaceIndex f = 0; f < chart_of.size(); ++f) {
    if (chart_of[f] >= slot.size()) slot.resize(chart_of[f] + 1, ~std::size_t{0});
    if (slot[chart_of[f]] == ~std::size_t{0})
      slot[chart_of[f]] = atlas.charts.size(), atlas.charts.emplace_back();
    atlas.charts[slot[chart_of[f]]].push_back(f);
  }
  return atlas;
}

//! Chart 0 (below, faces 0-8) juts into chart 1 (above, faces 9-14) as a wedge of two faces with its tip at
//! v = (0, 1) and the vertex c = (0, 0.3) inside chart 0 at its base: the boundary a - v - b (2.83) gets
//! shorter through c (2.09). Neither face has two edges on chart 1, so only moving the fan at v as a whole
//! helps. `lift`: the height (z) of chart 1's three outer vertices, which creases the wedge's spokes.
TriangleMesh wedge_mesh(double lift) {
  TriangleMesh mesh;
  const double xy[][2] = {{0, 1}, {-1, 0},     {1, 0}, {0, 0.3},   {-0.5, -1}, {0.5, -1}, {-2, 0},
                          {2, 0}, {-1.5, 1.5}, {0, 2}, {1.5, 1.5}, {-2, -1},   {2, -1}};
  for (const auto& p : xy) mesh.positions.emplace_back(p[0], p[1], 0.0);
  for (VertexIndex v : {8u, 9u, 10u}) mesh.positions[v].z() = lift;
  mesh.triangles = {{0, 1, 3},  {0, 3, 2},  {1, 4, 3},  {3, 4, 5},  {3, 5, 2},
                    {6, 11, 1}, {1, 11, 4}, {2, 5, 12}, {2, 12, 7}, {0, 2, 10},
                    {0, 10, 9}, {0, 9, 8},  {0, 8, 1},  {1, 8, 6},  {2, 7, 10}};
  return mesh;
}

//! Faces 9 and up in chart 1, the others in chart 0.
std::vector<FaceIndex> wedge_charts(const Topology& topo) {
  std::vector<FaceIndex> chart_of(topo.faces.size(), 0);
  for (FaceIndex f = 9; f < topo.faces.size(); ++f) chart_of[f] = 1;
  return chart_of;
}

TEST(SmoothBoundaries, AWedgeOfTwoFacesMovesToTheChartItJutsInto) {
  const Topology topo = segtest::build(wedge_mesh(0.0));
  std::vector<FaceIndex> chart_of = wedge_charts(topo);
  const double before = boundary_length(topo, chart_of);
  RunContext run;
  ASSERT_TRUE(smooth_boundaries(topo, SegmentOptions{}, chart_of, 2, run));
  std::vector<FaceIndex> expected(topo.faces.size(), 0);
  for (FaceIndex f : {0u, 1u, 9u, 10u, 11u, 12u, 13u, 14u}) expected[f] = 1;
  EXPECT_EQ(chart_of, expected);
  EXPECT_NEAR(boundary_length(topo, chart_of), before - (2 * std::sqrt(2.0) - 2 * std::sqrt(1.09)), 1e-12);
  segtest::expect_valid_atlas(topo, atlas_of(chart_of));
}

TEST(SmoothBoundaries, AWedgeWhoseTipTouchesAnotherFanStays) {
  // One more face of chart 1 meets the others only at the tip v: v has two fans, and moving the wedge
  // would leave chart 1 pinched there.
  TriangleMesh mesh = wedge_mesh(0.0);
  mesh.positions.emplace_back(0.5, 2, 0.5);
  mesh.positions.emplace_back(-0.5, 2, 0.5);
  mesh.triangles.push_back({0, 13, 14});
  const Topology topo = segtest::build(mesh);
  std::vector<FaceIndex> chart_of = wedge_charts(topo);
  const std::vector<FaceIndex> before = chart_of;
  RunContext run;
  ASSERT_TRUE(smooth_boundaries(topo, SegmentOptions{}, chart_of, 2, run));
  EXPECT_EQ(chart_of, before);
}

TEST(SmoothBoundaries, AWedgeAcrossAHardEdgeStays) {
  // Chart 1's outer vertices lifted by 1.5: the wedge's spokes, which would become interior edges of chart
  // 1, are creases of about 47 degrees, sharper than hard_angle 30.
  const Topology topo = segtest::build(wedge_mesh(1.5));
  std::vector<FaceIndex> chart_of = wedge_charts(topo);
  const std::vector<FaceIndex> before = chart_of;
  RunContext run;
  SegmentOptions options;
  options.hard_angle = 30.0;
  ASSERT_TRUE(smooth_boundaries(topo, options, chart_of, 2, run));
  EXPECT_EQ(chart_of, before);
}

TEST(SmoothBoundaries, AStraightBoundaryStays) {
  const Topology topo = segtest::build(fixtures::grid_plane(kCells, kCells));
  std::vector<FaceIndex> chart_of = split_at_middle_row(topo);
  const std::vector<FaceIndex> before = chart_of;
  RunContext run;
  ASSERT_TRUE(smooth_boundaries(topo, SegmentOptions{}, chart_of, 2, run));
  EXPECT_EQ(chart_of, before);
}

}  // namespace
}  // namespace unfold
