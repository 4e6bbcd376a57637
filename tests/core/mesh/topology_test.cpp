#include "mesh/topology.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/fixtures.h"

namespace unfold {
namespace {

Topology build(const TriangleMesh& mesh) {
  RunContext run;
  auto topo = build_topology(mesh, run);
  EXPECT_TRUE(topo.has_value()) << (topo ? "" : topo.error().message);
  return topo ? std::move(*topo) : Topology{};
}

// Every corner its own vertex: the unwelded "soup" of a mesh.
TriangleMesh split_vertices(const TriangleMesh& mesh) {
  TriangleMesh soup;
  for (const Triangle& t : mesh.triangles) {
    const VertexIndex base = VertexIndex(soup.positions.size());
    for (VertexIndex v : t) soup.positions.push_back(mesh.positions[v]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  return soup;
}

std::size_t count_links(const Topology& topo) {
  std::size_t links = 0;
  for (const auto& n : topo.neighbor)
    for (FaceIndex g : n) links += g != kNone;
  return links;
}

// neighbor[f][i] = g implies g links back to f across the same edge, traversed the other way.
void expect_consistent_links(const Topology& topo) {
  for (FaceIndex f = 0; f < topo.faces.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const FaceIndex g = topo.neighbor[f][i];
      if (g == kNone) continue;
      ASSERT_LT(g, topo.faces.size());
      const VertexIndex a = topo.faces[f][i], b = topo.faces[f][(i + 1) % 3];
      int back = -1;
      for (int j = 0; j < 3; ++j)
        if (topo.faces[g][j] == b && topo.faces[g][(j + 1) % 3] == a) back = j;
      ASSERT_GE(back, 0) << "face " << g << " does not traverse edge (" << b << "," << a << ")";
      EXPECT_EQ(topo.neighbor[g][back], f);
    }
}

TEST(Topology, WeldsASoupBackToTheGrid) {
  const int n = 5, m = 3;
  const TriangleMesh grid = fixtures::grid_plane(n, m);
  const Topology welded = build(grid);
  const TriangleMesh soup_mesh = split_vertices(grid);
  const Topology soup = build(soup_mesh);
  EXPECT_EQ(soup.positions.size(), std::size_t((n + 1) * (m + 1)));
  EXPECT_EQ(soup.repairs.welded_vertices, 3u * grid.triangles.size() - (n + 1) * (m + 1));
  EXPECT_EQ(welded.repairs.welded_vertices, 0u);
  // Same faces, same order: the links must be identical, and cover every interior edge twice.
  EXPECT_EQ(soup.neighbor, welded.neighbor);
  const std::size_t edges = n * (m + 1) + m * (n + 1) + n * m, boundary = 2 * (n + m);
  EXPECT_EQ(count_links(soup), 2 * (edges - boundary));
  expect_consistent_links(soup);
  for (std::size_t v = 0; v < soup.weld.size(); ++v)
    EXPECT_EQ(soup.positions[soup.weld[v]], soup_mesh.positions[v]);
}

TEST(Topology, NegativeZeroWeldsWithZero) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-0.0, 0, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {2, 1, 4}, {3, 1, 2}};
  const Topology topo = build(mesh);
  EXPECT_EQ(topo.positions.size(), 4u);
  EXPECT_EQ(topo.weld[3], topo.weld[0]);
}

TEST(Topology, ClosedMeshesAreFullyLinked) {
  for (const TriangleMesh& mesh : {fixtures::cube(3), fixtures::uv_sphere(8, 12), fixtures::torus(12, 8)}) {
    const Topology topo = build(mesh);
    EXPECT_EQ(count_links(topo), 3 * mesh.triangles.size());
    EXPECT_EQ(topo.repairs.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.repairs.inconsistent_edges, 0u);
    EXPECT_EQ(topo.repairs.degenerate_faces, 0u);
    expect_consistent_links(topo);
  }
}

TEST(Topology, BookEdgeLinksNothing) {
  TriangleMesh mesh;  // three pages on the spine (0, 1), plus one ordinary face on page 0
  mesh.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}, {1, 0, 1}};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {2, 1, 5}};
  const Topology topo = build(mesh);
  EXPECT_EQ(topo.repairs.nonmanifold_edges, 1u);
  EXPECT_EQ(topo.neighbor[1], (std::array<FaceIndex, 3>{kNone, kNone, kNone}));
  EXPECT_EQ(topo.neighbor[2], (std::array<FaceIndex, 3>{kNone, kNone, kNone}));
  EXPECT_EQ(topo.neighbor[0][0], kNone);  // the spine
  EXPECT_EQ(topo.neighbor[0][1], 3u);     // edge (1, 2) is ordinary
  EXPECT_EQ(count_links(topo), 2u);
  expect_consistent_links(topo);
}

TEST(Topology, InconsistentWindingIsNotLinked) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, -1, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}, {1, 4, 2}};  // face 1 runs 0 -> 1 like face 0; face 2 is fine
  const Topology topo = build(mesh);
  EXPECT_EQ(topo.repairs.inconsistent_edges, 1u);
  EXPECT_EQ(topo.neighbor[0][0], kNone);
  EXPECT_EQ(topo.neighbor[1][0], kNone);
  EXPECT_EQ(topo.neighbor[0][1], 2u);
  EXPECT_EQ(topo.neighbor[2][2], 0u);
  expect_consistent_links(topo);
}

TEST(Topology, DegenerateFacesAreMarkedAndIsolated) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0, 0}, {0.5, 0.5, 0}, {1, 1e-20, 0}};
  mesh.triangles = {
      {0, 1, 2},  // fine
      {1, 3, 2},  // fine, links to 0
      {0, 1, 4},  // collinear: zero area
      {1, 1, 2},  // repeated vertex
      {1, 2, 5},  // collinear: point 5 on edge (1, 2)
      {0, 6, 1},  // area 5e-21, below 1e-12 of the total
  };
  const Topology topo = build(mesh);
  EXPECT_EQ(topo.degenerate, (std::vector<std::uint8_t>{0, 0, 1, 1, 1, 1}));
  EXPECT_EQ(topo.repairs.degenerate_faces, 4u);
  for (FaceIndex f = 2; f < 6; ++f) {
    EXPECT_EQ(topo.neighbor[f], (std::array<FaceIndex, 3>{kNone, kNone, kNone}));
    EXPECT_EQ(topo.areas[f], 0.0);
    EXPECT_EQ(topo.normals[f], Eigen::Vector3d::Zero());
  }
  EXPECT_EQ(topo.neighbor[0][1], 1u);
  EXPECT_EQ(topo.neighbor[0][0], kNone);  // edge (0, 1) is also used by degenerate faces, which never count
  expect_consistent_links(topo);
}

TEST(Topology, NormalsAndAreas) {
  const Topology topo = build(fixtures::grid_plane(4, 2, 2.0, 3.0));
  double total = 0.0;
  for (FaceIndex f = 0; f < topo.faces.size(); ++f) {
    EXPECT_NEAR((topo.normals[f] - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
    total += topo.areas[f];
  }
  EXPECT_NEAR(total, 6.0, 1e-12);
  const Topology cube = build(fixtures::cube(2));
  for (FaceIndex f = 0; f < cube.faces.size(); ++f) {  // outward: the normal points along the centroid
    const auto& t = cube.faces[f];
    const Eigen::Vector3d c = (cube.positions[t[0]] + cube.positions[t[1]] + cube.positions[t[2]]) / 3.0;
    EXPECT_GT(cube.normals[f].dot(c), 0.9) << f;
  }
}

TEST(Topology, RejectsBadInput) {
  RunContext run;
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 3}};
  auto out_of_range = build_topology(mesh, run);
  ASSERT_FALSE(out_of_range);
  EXPECT_EQ(out_of_range.error().code, Errc::invalid_argument);
  mesh.triangles = {{0, 1, 2}};
  mesh.positions[1].x() = std::numeric_limits<double>::quiet_NaN();
  auto nan = build_topology(mesh, run);
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().code, Errc::invalid_argument);
}

TEST(Topology, HonoursCancellation) {
  RunContext run;
  run.cancel();
  auto topo = build_topology(fixtures::grid_plane(4, 4), run);
  ASSERT_FALSE(topo);
  EXPECT_EQ(topo.error().code, Errc::cancelled);
}

TEST(Topology, EmptyMeshIsEmpty) {
  const Topology topo = build(TriangleMesh{});
  EXPECT_TRUE(topo.faces.empty());
  EXPECT_TRUE(topo.positions.empty());
}

}  // namespace
}  // namespace unfold
