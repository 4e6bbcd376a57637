#include "segment/segment.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <string_view>

#include "core/segment/atlas_checks.h"
#include "io/scene.h"
#include "support/corpus.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

using segtest::build;
using segtest::expect_valid_atlas;
using segtest::segment_ok;

struct Named {
  std::string name;
  TriangleMesh mesh;
};

std::vector<Named> sweep() {
  return {{"grid_plane", fixtures::grid_plane(12, 9)},
          {"cylinder_patch", fixtures::cylinder_patch(16, 4, 1.0, 3.0, 2.0)},
          {"cube", fixtures::cube(4)},
          {"uv_sphere", fixtures::uv_sphere(12, 24)},
          {"torus", fixtures::torus(24, 12)},
          {"hemisphere", fixtures::hemisphere(8, 24)}};
}

SegmentOptions unlimited() {  // the disc rule alone has to cut the charts
  SegmentOptions options;
  options.max_normal_deviation = 180.0;
  options.hard_angle = 180.0;
  return options;
}

TEST(Segment, FixturesGiveDiscCharts) {
  for (const auto& [name, mesh] : sweep()) {
    SCOPED_TRACE(name);
    const Topology topo = build(mesh);
    const Atlas atlas = segment_ok(topo);
    expect_valid_atlas(topo, atlas);
    segtest::expect_hard_edges_are_seams(topo, atlas, SegmentOptions{}.hard_angle);
  }
}

TEST(Segment, HardEdgesStaySeams) {
  SegmentOptions options;
  options.hard_angle = 12.0;  // between the dihedral angles of these meshes' edge families
  options.max_normal_deviation = 180.0;
  for (const TriangleMesh& mesh :
       {fixtures::torus(48, 24), fixtures::torus(16, 8), fixtures::uv_sphere(24, 20),
        fixtures::hemisphere(12, 40), segtest::tangle(12, 150, 5)}) {
    const Topology topo = build(mesh);
    const Atlas atlas = segment_ok(topo, options);
    expect_valid_atlas(topo, atlas);
    segtest::expect_hard_edges_are_seams(topo, atlas, options.hard_angle);
  }
}

TEST(Segment, DiscRuleAloneCutsClosedSurfaces) {
  for (const auto& [name, mesh] : sweep()) {
    SCOPED_TRACE(name);
    const Topology topo = build(mesh);
    const Atlas atlas = segment_ok(topo, unlimited());
    expect_valid_atlas(topo, atlas);
    if (name == "cube" || name == "uv_sphere" || name == "torus") {
      EXPECT_GE(atlas.charts.size(), 2u);
    }
  }
}

TEST(Segment, FlatGridIsOneChart) {
  const Topology topo = build(fixtures::grid_plane(20, 7));
  const Atlas atlas = segment_ok(topo);
  ASSERT_EQ(atlas.charts.size(), 1u);
  EXPECT_EQ(atlas.charts[0].size(), topo.faces.size());
}

// A flat ring grows as several discs (a disc cannot close around the hole); being coplanar they are joined
// into one chart, which is cut once to be a disc.
TEST(Segment, CoplanarChartsAreJoinedAndCutToADisc) {
  const Topology topo = build(fixtures::flat_ring(10, 4));
  const Atlas atlas = segment_ok(topo);
  expect_valid_atlas(topo, atlas);
  ASSERT_EQ(atlas.charts.size(), 1u);
  EXPECT_EQ(atlas.charts[0].size(), topo.faces.size());
  ASSERT_EQ(atlas.cuts.size(), 1u);
  EXPECT_FALSE(atlas.cuts[0].empty());
  SegmentOptions apart;
  apart.coplanar_degrees = 0.0;
  const Atlas grown = segment_ok(topo, apart);
  expect_valid_atlas(topo, grown);
  EXPECT_GE(grown.charts.size(), 2u);
  EXPECT_TRUE(grown.cuts.empty());
}

std::vector<FaceIndex> all_faces(const Topology& topo) {
  std::vector<FaceIndex> faces(topo.faces.size());
  std::iota(faces.begin(), faces.end(), FaceIndex{0});
  return faces;
}

TEST(Segment, PlanarChartsAreHalvedAcrossTheirLongSide) {
  const Topology square = build(fixtures::grid_plane(10, 10));
  const auto halves = halve_planar_chart(square, all_faces(square), 1.5);
  ASSERT_TRUE(halves.has_value());
  ASSERT_EQ(halves->size(), 2u);
  EXPECT_EQ((*halves)[0].size(), 100u);
  EXPECT_EQ((*halves)[1].size(), 100u);
  for (const auto& half : *halves) EXPECT_TRUE(is_disc(square, half));
  const Topology strip = build(fixtures::grid_plane(30, 10, 3.0, 1.0));
  EXPECT_FALSE(halve_planar_chart(strip, all_faces(strip), 1.5).has_value());  // 3:1, longer than 1.5:1
  // A ring's halves are discs (U shapes): no cut needed.
  const Topology ring = build(fixtures::flat_ring(10, 4));
  const std::vector<FaceIndex> ring_faces = all_faces(ring);
  const auto ring_halves = halve_planar_chart(ring, ring_faces, 1.5);
  ASSERT_TRUE(ring_halves.has_value());
  ASSERT_EQ(ring_halves->size(), 2u);
  RunContext run;
  for (const auto& half : *ring_halves) {
    auto cut = disc_cut(ring, half, run);
    ASSERT_TRUE(cut.has_value());
    EXPECT_TRUE(cut->empty());
  }
  auto whole = disc_cut(ring, ring_faces, run);
  ASSERT_TRUE(whole.has_value());
  EXPECT_FALSE(whole->empty());
}

// Charts that only lie near one plane stay apart: two halves of a ring, each flat, tilted 3 degrees apart.
TEST(Segment, ChartsTiltedApartAreNotJoined) {
  TriangleMesh mesh = fixtures::flat_ring(10, 4);
  for (Eigen::Vector3d& p : mesh.positions)
    if (p.x() > 0.5) p.z() = std::tan(3.0 * std::numbers::pi / 180.0) * (p.x() - 0.5);
  const Topology topo = build(mesh);
  const Atlas atlas = segment_ok(topo);
  expect_valid_atlas(topo, atlas);
  EXPECT_GE(atlas.charts.size(), 2u);
}

// The segmentation with the flat joins off: growth's charts alone.
Atlas unjoined(const Topology& topo) {
  SegmentOptions apart;
  apart.flat_curvature = 0.0;
  return segment_ok(topo, apart);
}

// Growth cuts `topo` into several charts, and the flat joins leave them as they are.
void expect_nothing_joined(const Topology& topo) {
  const Atlas grown = unjoined(topo);
  ASSERT_GE(grown.charts.size(), 2u);
  EXPECT_EQ(segment_ok(topo).charts, grown.charts);
}

// 172 degrees of a cylinder: growth's 55-degree normal bound cuts it, but it is developable, so the pieces
// are joined again into one chart (a 3 x 2 rectangle unrolled, compact enough).
TEST(Segment, DevelopablePiecesAreJoined) {
  const Topology topo = build(fixtures::cylinder_patch(48, 8, 1.0, 3.0, 2.0));
  const Atlas atlas = segment_ok(topo);
  expect_valid_atlas(topo, atlas);
  ASSERT_EQ(atlas.charts.size(), 1u);
  EXPECT_EQ(atlas.charts[0].size(), topo.faces.size());
  const Atlas grown = unjoined(topo);
  EXPECT_GE(grown.charts.size(), 2u);
  EXPECT_EQ(atlas.flat_joins, grown.charts.size() - 1);  // each join removed one chart
  EXPECT_EQ(grown.flat_joins, 0u);
}

// The same arc 0.5 high would unroll to a 6:1 strip, which packs worse than its two 3:1 pieces.
TEST(Segment, FlatJoinsStopShortOfLongStrips) {
  expect_nothing_joined(build(fixtures::cylinder_patch(48, 4, 1.0, 3.0, 0.5)));
}

// Curved charts are never joined, however gently they curve: a hemisphere's vertices each have curvature.
TEST(Segment, CurvedPiecesAreNotJoined) { expect_nothing_joined(build(fixtures::hemisphere(16, 48))); }

// A full tube is developable too, but joining all its pieces would close it around: every join keeps a disc.
TEST(Segment, FlatJoinsNeverCloseALoop) {
  TriangleMesh tube = fixtures::cylinder_patch(48, 8, 1.0, 2.0 * std::numbers::pi, 4.0);
  for (Eigen::Vector3d& p : tube.positions)  // the last column onto the first, so that the two weld
    if (std::abs(p.y()) < 1e-9) p = {std::round(p.x()), 0.0, p.z()};
  const Topology topo = build(tube);
  ASSERT_EQ(topo.positions.size(), 48u * 9u);
  const Atlas atlas = segment_ok(topo);
  expect_valid_atlas(topo, atlas);
  EXPECT_TRUE(atlas.cuts.empty());
  EXPECT_LT(atlas.charts.size(), unjoined(topo).charts.size());
}

TEST(Segment, CubeGivesItsSixSides) {
  const Topology topo = build(fixtures::cube(4));
  SegmentOptions options;
  options.hard_angle = 60.0;
  const Atlas atlas = segment_ok(topo, options);
  expect_valid_atlas(topo, atlas);
  ASSERT_EQ(atlas.charts.size(), 6u);
  for (const auto& chart : atlas.charts) {
    EXPECT_EQ(chart.size(), 32u);
    for (FaceIndex f : chart) EXPECT_NEAR((topo.normals[f] - topo.normals[chart[0]]).norm(), 0.0, 1e-12);
  }
}

TEST(Segment, NormalDeviationLimitsCharts) {
  const Topology topo = build(fixtures::uv_sphere(24, 48));
  SegmentOptions tight;
  tight.max_normal_deviation = 20.0;
  const Atlas narrow = segment_ok(topo, tight);
  const Atlas wide = segment_ok(topo);
  expect_valid_atlas(topo, narrow);
  EXPECT_GT(narrow.charts.size(), wide.charts.size());
  // A face joins only within the limit of the running mean; the final mean drifts, but not by the whole cone.
  for (const auto& chart : narrow.charts) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (FaceIndex f : chart) mean += topo.areas[f] * topo.normals[f];
    mean.normalize();
    for (FaceIndex f : chart)
      EXPECT_GT(topo.normals[f].dot(mean), std::cos(2 * 20.0 * std::numbers::pi / 180.0));
  }
}

TEST(Segment, DegenerateFacesAreInNoChart) {
  TriangleMesh mesh = fixtures::grid_plane(4, 4);
  mesh.triangles.push_back({0, 1, 2});  // collinear: vertices 0, 1, 2 lie on y = 0
  mesh.triangles.push_back({3, 3, 7});
  const Topology topo = build(mesh);
  ASSERT_EQ(topo.repairs.degenerate_faces, 2u);
  expect_valid_atlas(topo, segment_ok(topo));
}

TEST(Segment, TanglesStillGiveDiscs) {
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE(seed);
    const Topology topo = build(segtest::tangle(8 + seed, 20 + 10 * seed, seed));
    expect_valid_atlas(topo, segment_ok(topo, unlimited()));
  }
}

TEST(Segment, PinchedVerticesAreEnteredOnce) {
  // Two grid vertices moved onto one position: a non-manifold vertex that links cannot see.
  TriangleMesh mesh = fixtures::grid_plane(6, 6);
  mesh.positions[8] = mesh.positions[40];
  mesh.positions[10] = mesh.positions[38];
  const Topology topo = build(mesh);
  ASSERT_EQ(topo.positions.size(), 47u);
  const Atlas atlas = segment_ok(topo, unlimited());
  expect_valid_atlas(topo, atlas);
}

TEST(Segment, SmallChartsAreAbsorbed) {
  // A spike: the fan around one lifted grid vertex tilts 60-70 degrees, beyond max_normal_deviation, so
  // growing leaves it (and the slit the disc rule needs around it) as small charts; absorption folds them
  // back.
  TriangleMesh mesh = fixtures::grid_plane(6, 6);
  mesh.positions[3 * 7 + 3].z() = 0.3;
  const Topology topo = build(mesh);
  SegmentOptions keep;
  keep.small_chart_faces = 0;
  const Atlas before = segment_ok(topo, keep);
  const Atlas after = segment_ok(topo);
  expect_valid_atlas(topo, before);
  expect_valid_atlas(topo, after);
  auto smallest = [](const Atlas& atlas) {
    std::size_t n = SIZE_MAX;
    for (const auto& chart : atlas.charts) n = std::min(n, chart.size());
    return n;
  };
  EXPECT_GE(before.charts.size(), 2u);
  EXPECT_LT(after.charts.size(), before.charts.size());
  EXPECT_GE(smallest(after), 8u);
}

TEST(Segment, IsDeterministic) {
  for (const TriangleMesh& mesh : {fixtures::torus(30, 14), segtest::tangle(20, 300, 7)}) {
    const Topology topo = build(mesh);
    EXPECT_EQ(segment_ok(topo).charts, segment_ok(topo).charts);
    EXPECT_EQ(segment_ok(topo, unlimited()).charts, segment_ok(topo, unlimited()).charts);
  }
}

TEST(Segment, RejectsBadOptionsAndHonoursCancellation) {
  const Topology topo = build(fixtures::grid_plane(3, 3));
  RunContext run;
  SegmentOptions bad;
  bad.max_normal_deviation = 0.0;
  auto out = segment(topo, bad, run);
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().code, Errc::invalid_argument);
  bad = {};
  bad.hard_angle = std::nan("");
  EXPECT_FALSE(segment(topo, bad, run));
  const Topology big = build(fixtures::grid_plane(200, 200));
  run.cancel();
  auto cancelled = segment(big, {}, run);
  ASSERT_FALSE(cancelled);
  EXPECT_EQ(cancelled.error().code, Errc::cancelled);
}

// A noisy closed surface: region growing leaves ragged boundaries there, which the smoothing pass wears
// down by moving faces between charts; the charts must still be discs with hard edges as seams.
TEST(Segment, NoisySurfaceStillGivesDiscs) {
  TriangleMesh mesh = fixtures::uv_sphere(60, 120);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {  // deterministic radial jitter of +-0.5%
    const double h = double((i * 2654435761u) % 1000) / 1000.0;
    mesh.positions[i] *= 1.0 + 0.01 * (h - 0.5);
  }
  const Topology topo = build(mesh);
  const Atlas atlas = segment_ok(topo);
  expect_valid_atlas(topo, atlas);
  segtest::expect_hard_edges_are_seams(topo, atlas, SegmentOptions{}.hard_angle);
}

// A cancel that arrives while one big chart is still growing (a flat grid grows as a single chart) stops the
// segmentation at its next poll: an error, and no progress reported after the cancel.
TEST(Segment, CancelFromProgressStopsMidChart) {
  const Topology big = build(fixtures::grid_plane(200, 200));  // 80k faces, one chart
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  int reports_after_cancel = 0;
  double cancelled_at = -1.0;
  RunContext run(cancel, [&](std::string_view stage, double fraction) {
    if (stage != "segment") return;
    if (cancel->load()) {
      ++reports_after_cancel;
    } else if (fraction > 0.0 && fraction < 0.5) {
      cancelled_at = fraction;
      cancel->store(true);
    }
  });
  auto out = segment(big, {}, run);
  ASSERT_GT(cancelled_at, 0.0) << "no progress was reported while the chart grew";
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().code, Errc::cancelled);
  EXPECT_EQ(reports_after_cancel, 0);
}

TEST(Segment, EmptyTopologyHasNoCharts) {
  const Topology topo = build(TriangleMesh{});
  EXPECT_TRUE(segment_ok(topo).charts.empty());
}

// Corpus meshes with awkward topology; skipped while the file or the reader is unavailable.
class SegmentCorpus : public ::testing::TestWithParam<const char*> {};

TEST_P(SegmentCorpus, ChartsAreDiscs) {
  UNFOLD_REQUIRE_CORPUS_FILE(GetParam());
  const auto bytes = corpus::read(GetParam());
  auto scene = read_scene(bytes, ReadOptions{});
  if (!scene) GTEST_SKIP() << "read_scene failed: " << scene.error().message;
  ASSERT_FALSE(scene->primitives.empty());
  for (const auto& primitive : scene->primitives) {
    RunContext run;
    auto topo = build_topology(primitive.mesh_data, run);
    ASSERT_TRUE(topo) << topo.error().message;
    const Atlas atlas = segment_ok(*topo);
    expect_valid_atlas(*topo, atlas);
    segtest::expect_hard_edges_are_seams(*topo, atlas, SegmentOptions{}.hard_angle);
    std::size_t faces = 0;
    for (const auto& chart : atlas.charts) faces += chart.size();
    EXPECT_EQ(faces, topo->faces.size() - topo->repairs.degenerate_faces);
  }
}

INSTANTIATE_TEST_SUITE_P(Synthetic, SegmentCorpus,
                         ::testing::Values("synthetic/genus3_triple_torus.glb", "synthetic/torus_genus1.glb",
                                           "synthetic/sphere_genus0.glb", "synthetic/moebius_strip.glb",
                                           "synthetic/nonmanifold_edges.glb",
                                           "synthetic/nonmanifold_vertex_cones.glb",
                                           "synthetic/inconsistent_winding.glb",
                                           "synthetic/degenerate_and_duplicates.glb",
                                           "synthetic/disc_with_holes.glb", "synthetic/unindexed_soup.glb",
                                           "synthetic/thin_cylinder.glb", "scans/spot.glb"));

}  // namespace
}  // namespace unfold
