#include <gtest/gtest.h>

#include "core/segment/atlas_checks.h"
#include "segment/segment.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

using segtest::build;

std::vector<FaceIndex> range(FaceIndex n) {
  std::vector<FaceIndex> faces(n);
  for (FaceIndex f = 0; f < n; ++f) faces[f] = f;
  return faces;
}

// Faces of an n x n grid_plane covering quads (i, j) for which keep(i, j) holds.
std::vector<FaceIndex> quads(int n, auto keep) {
  std::vector<FaceIndex> faces;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (keep(i, j)) {
        faces.push_back(FaceIndex(2 * (j * n + i)));
        faces.push_back(FaceIndex(2 * (j * n + i) + 1));
      }
  return faces;
}

TEST(IsDisc, AcceptsDiscs) {
  for (const TriangleMesh& mesh : {fixtures::grid_plane(5, 3), fixtures::hemisphere(5, 12),
                                   fixtures::cylinder_patch(8, 2, 1.0, 2.5, 1.0)}) {
    const Topology topo = build(mesh);
    EXPECT_TRUE(is_disc(topo, range(FaceIndex(topo.faces.size()))));
  }
  const Topology grid = build(fixtures::grid_plane(2, 2));
  EXPECT_TRUE(is_disc(grid, std::vector<FaceIndex>{3}));
}

TEST(IsDisc, RejectsClosedSurfaces) {
  for (const TriangleMesh& mesh : {fixtures::uv_sphere(6, 8), fixtures::torus(8, 6), fixtures::cube(1)}) {
    const Topology topo = build(mesh);
    EXPECT_FALSE(is_disc(topo, range(FaceIndex(topo.faces.size()))));
  }
}

TEST(IsDisc, RejectsAnnulusPinchAndDisconnectedSets) {
  const Topology topo = build(fixtures::grid_plane(4, 4));
  // Annulus: every quad but the two central ones... a ring around quads (1..2, 1..2).
  EXPECT_FALSE(is_disc(topo, quads(4, [](int i, int j) { return i == 0 || j == 0 || i == 3 || j == 3; })));
  // A ring pinched at grid vertex (2, 2): quads (1,1) and (2,2) touch only there, joined the long way round.
  EXPECT_FALSE(is_disc(topo, quads(4, [](int i, int j) {
                         return (i == 1 && j == 1) || (j == 0 && i >= 1) || (i == 3 && j <= 2) ||
                                (i == 2 && j == 2);
                       })));
  // Two quads touching at one corner only.
  EXPECT_FALSE(
      is_disc(topo, quads(4, [](int i, int j) { return (i == 0 && j == 0) || (i == 1 && j == 1); })));
  // Two separate quads.
  EXPECT_FALSE(is_disc(topo, quads(4, [](int i, int j) { return j == 0 && (i == 0 || i == 3); })));
  EXPECT_FALSE(is_disc(topo, std::vector<FaceIndex>{}));
  EXPECT_FALSE(is_disc(topo, std::vector<FaceIndex>{0, 1, 1}));
  EXPECT_FALSE(is_disc(topo, std::vector<FaceIndex>{0, 1000}));
}

TEST(IsDisc, RejectsDegenerateFaces) {
  TriangleMesh mesh = fixtures::grid_plane(1, 1);
  mesh.triangles.push_back({0, 0, 1});
  const Topology topo = build(mesh);
  EXPECT_TRUE(is_disc(topo, std::vector<FaceIndex>{0, 1}));
  EXPECT_FALSE(is_disc(topo, std::vector<FaceIndex>{0, 1, 2}));
}

TEST(MakeChart, MapsBackToTheTopology) {
  const Topology topo = build(fixtures::hemisphere(4, 10));
  const std::vector<FaceIndex> faces = {7, 3, 12, 13, 14};
  const Chart chart = make_chart(topo, faces);
  ASSERT_EQ(chart.triangles.size(), faces.size());
  EXPECT_EQ(chart.to_mesh_face, faces);
  ASSERT_EQ(chart.positions.size(), chart.to_mesh_vertex.size());
  for (std::size_t t = 0; t < faces.size(); ++t)
    for (int c = 0; c < 3; ++c) {  // same corner order, so the same orientation
      const VertexIndex local = chart.triangles[t][c];
      ASSERT_LT(local, chart.positions.size());
      EXPECT_EQ(chart.to_mesh_vertex[local], topo.faces[faces[t]][c]);
      EXPECT_EQ(chart.positions[local], topo.positions[topo.faces[faces[t]][c]]);
    }
  // First-seen order: the first triangle's corners are chart vertices 0, 1, 2; no vertex appears twice.
  EXPECT_EQ(chart.triangles[0], (Triangle{0, 1, 2}));
  std::vector<VertexIndex> sorted = chart.to_mesh_vertex;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
}

TEST(MakeChart, VertexCountOfAGridChart) {
  const Topology topo = build(fixtures::grid_plane(6, 4));
  const Chart chart = make_chart(topo, range(FaceIndex(topo.faces.size())));
  EXPECT_EQ(chart.positions.size(), 35u);
  EXPECT_EQ(chart.triangles.size(), 48u);
}

}  // namespace
}  // namespace unfold
