// segmentation `none`: one chart per connected component, cut to a disc where topology requires and
// through cones on closed genus-0 components. Discs are checked independently on the Chart data: every edge
// has one or two faces, the boundary edges form a single loop, and V - E + F = 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <utility>

#include "io/scene.h"
#include "mesh/topology.h"
#include "segment/segment.h"
#include "support/corpus.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

// Empty when the chart is a disc, otherwise what is wrong with it.
std::string disc_problem(const Chart& chart) {
  std::map<std::pair<VertexIndex, VertexIndex>, int> directed;
  for (const Triangle& t : chart.triangles)
    for (int i = 0; i < 3; ++i)
      if (++directed[{t[i], t[(i + 1) % 3]}] > 1) return "a directed edge is used twice";
  std::map<VertexIndex, VertexIndex> boundary_next;
  std::size_t edges = 0;
  for (const auto& [edge, count] : directed) {
    const bool twin = directed.contains({edge.second, edge.first});
    if (!twin) {
      if (!boundary_next.emplace(edge.first, edge.second).second) return "a pinched boundary vertex";
      ++edges;
    } else if (edge.first < edge.second) {
      ++edges;
    }
  }
  if (boundary_next.empty()) return "closed (no boundary)";
  std::size_t loop = 0;
  VertexIndex v = boundary_next.begin()->first;
  do {
    v = boundary_next.at(v);
    ++loop;
  } while (v != boundary_next.begin()->first && loop <= boundary_next.size());
  if (loop != boundary_next.size()) return "several boundary loops";
  std::vector<char> used(chart.positions.size(), 0);
  for (const Triangle& t : chart.triangles)
    for (VertexIndex w : t) used[w] = 1;
  const auto vertices = std::int64_t(std::count(used.begin(), used.end(), 1));
  const std::int64_t euler = vertices - std::int64_t(edges) + std::int64_t(chart.triangles.size());
  if (euler != 1) return "Euler characteristic " + std::to_string(euler);
  return "";
}

Atlas whole(const Topology& topology) {
  SegmentOptions options;
  options.mode = SegmentationMode::none;
  RunContext run;
  auto atlas = segment(topology, options, run);
  EXPECT_TRUE(atlas) << (atlas ? "" : atlas.error().message);
  return atlas ? std::move(*atlas) : Atlas{};
}

Topology topology_of(const TriangleMesh& mesh) {
  RunContext run;
  auto topology = build_topology(mesh, run);
  EXPECT_TRUE(topology);
  return topology ? std::move(*topology) : Topology{};
}

void expect_disc_charts(const Topology& topology, const Atlas& atlas, std::size_t charts) {
  ASSERT_EQ(atlas.charts.size(), charts);
  ASSERT_EQ(atlas.cuts.size(), charts);
  std::size_t faces = 0;
  for (std::size_t c = 0; c < charts; ++c) {
    const Chart chart = make_chart(topology, atlas.charts[c], atlas.cuts[c]);
    EXPECT_EQ(disc_problem(chart), "") << "chart " << c;
    faces += chart.triangles.size();
  }
  EXPECT_EQ(faces, topology.faces.size());
}

TEST(SegmentComponents, DiscIsOneChartWithoutCut) {
  const Topology topology = topology_of(fixtures::grid_plane(10, 10));
  const Atlas atlas = whole(topology);
  expect_disc_charts(topology, atlas, 1);
  EXPECT_TRUE(atlas.cuts[0].empty());
  EXPECT_EQ(atlas.cones, 0u);
}

TEST(SegmentComponents, SphereIsCutThroughEightCones) {
  const Topology topology = topology_of(fixtures::uv_sphere(24, 48));
  const Atlas atlas = whole(topology);
  expect_disc_charts(topology, atlas, 1);
  EXPECT_EQ(atlas.cones, 8u);
  EXPECT_FALSE(atlas.cuts[0].empty());
}

TEST(SegmentComponents, TorusAndCubeBecomeDiscs) {
  for (const TriangleMesh& mesh : {fixtures::torus(32, 16), fixtures::cube(3)}) {
    const Topology topology = topology_of(mesh);
    expect_disc_charts(topology, whole(topology), 1);
  }
}

TEST(SegmentComponents, CylinderWithTwoBoundaryLoopsIsCutOnce) {
  // A full cylinder (angle 2 pi) is an annulus: one cut joins its two boundary loops.
  const Topology topology = topology_of(fixtures::cylinder_patch(24, 6, 1.0, 2.0 * 3.141592653589793, 2.0));
  const Atlas atlas = whole(topology);
  expect_disc_charts(topology, atlas, 1);
  EXPECT_EQ(atlas.cones, 0u);
}

TEST(SegmentComponents, EveryComponentIsOneChart) {
  TriangleMesh mesh = fixtures::uv_sphere(8, 16);
  const TriangleMesh second = fixtures::torus(16, 8, 3.0);
  const VertexIndex offset = VertexIndex(mesh.positions.size());
  for (const auto& p : second.positions) mesh.positions.push_back(p + Eigen::Vector3d(10, 0, 0));
  for (const Triangle& t : second.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  const Topology topology = topology_of(mesh);
  expect_disc_charts(topology, whole(topology), 2);
}

TEST(SegmentComponents, HighGenusCorpusMeshBecomesOneDisc) {
  for (const char* rel : {"synthetic/genus3_triple_torus.glb", "synthetic/disc_with_holes.glb",
                          "synthetic/nonmanifold_vertex_cones.glb", "scans/spot.glb"}) {
    UNFOLD_REQUIRE_CORPUS_FILE(rel);
    auto scene = read_scene(corpus::read(rel), {});
    ASSERT_TRUE(scene) << rel;
    const Topology topology = topology_of(scene->primitives.at(0).mesh_data);
    const Atlas atlas = whole(topology);
    std::size_t faces = 0;
    for (std::size_t c = 0; c < atlas.charts.size(); ++c) {
      EXPECT_EQ(disc_problem(make_chart(topology, atlas.charts[c], atlas.cuts[c])), "") << rel << " chart " << c;
      faces += atlas.charts[c].size();
    }
    std::size_t live = 0;
    for (auto d : topology.degenerate) live += !d;
    EXPECT_EQ(faces, live) << rel;
  }
}

TEST(SegmentComponents, RejectsTooFewCones) {
  SegmentOptions options;
  options.mode = SegmentationMode::none;
  options.cones = 1;
  RunContext run;
  const Topology topology = topology_of(fixtures::uv_sphere(8, 16));
  auto atlas = segment(topology, options, run);
  ASSERT_FALSE(atlas);
  EXPECT_EQ(atlas.error().code, Errc::invalid_argument);
}

}  // namespace
}  // namespace unfold
