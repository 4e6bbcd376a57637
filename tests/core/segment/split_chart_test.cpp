#include <gtest/gtest.h>

#include <numeric>

#include "core/segment/atlas_checks.h"
#include "segment/segment.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

using segtest::build;

std::vector<FaceIndex> all_faces(const Topology& topo) {
  std::vector<FaceIndex> faces;
  for (FaceIndex f = 0; f < topo.faces.size(); ++f)
    if (!topo.degenerate[f]) faces.push_back(f);
  return faces;
}

// Parts are discs, at least two, and partition the input.
void expect_valid_split(const Topology& topo, std::span<const FaceIndex> input) {
  RunContext run;
  auto parts = split_chart(topo, input, run);
  ASSERT_TRUE(parts) << parts.error().message;
  EXPECT_GE(parts->size(), 2u);
  std::vector<FaceIndex> together;
  for (const auto& part : *parts) {
    EXPECT_TRUE(is_disc(topo, part)) << "a part of " << part.size() << " faces is not a disc";
    together.insert(together.end(), part.begin(), part.end());
  }
  std::vector<FaceIndex> expected(input.begin(), input.end());
  std::sort(expected.begin(), expected.end());
  std::sort(together.begin(), together.end());
  EXPECT_EQ(together, expected);
}

TEST(SplitChart, SplitsDiscsIntoDiscs) {
  for (const TriangleMesh& mesh : {fixtures::grid_plane(10, 10), fixtures::hemisphere(6, 16),
                                   fixtures::cylinder_patch(12, 3, 1.0, 2.0, 1.0)}) {
    const Topology topo = build(mesh);
    const auto faces = all_faces(topo);
    ASSERT_TRUE(is_disc(topo, faces));
    expect_valid_split(topo, faces);
  }
}

TEST(SplitChart, GridSplitsIntoTwoBalancedHalves) {
  const Topology topo = build(fixtures::grid_plane(8, 8));
  RunContext run;
  auto parts = split_chart(topo, all_faces(topo), run);
  ASSERT_TRUE(parts);
  ASSERT_GE(parts->size(), 2u);
  // Grown at once from opposite corners: neither of the two largest parts should hold almost everything.
  std::vector<std::size_t> sizes;
  for (const auto& part : *parts) sizes.push_back(part.size());
  std::sort(sizes.rbegin(), sizes.rend());
  EXPECT_GE(sizes[1], topo.faces.size() / 4);
}

TEST(SplitChart, SplitsEveryChartOfASegmentation) {
  for (const TriangleMesh& mesh : {fixtures::uv_sphere(10, 20), fixtures::torus(20, 10), fixtures::cube(3)}) {
    const Topology topo = build(mesh);
    const Atlas atlas = segtest::segment_ok(topo);
    for (const auto& chart : atlas.charts)
      if (chart.size() >= 2) expect_valid_split(topo, chart);
  }
}

TEST(SplitChart, PartsAreDiscsEvenForNonDiscInput) {
  for (const TriangleMesh& mesh :
       {fixtures::torus(16, 8), fixtures::uv_sphere(6, 10), segtest::tangle(15, 120, 3)}) {
    const Topology topo = build(mesh);
    expect_valid_split(topo, all_faces(topo));
  }
}

TEST(SplitChart, TwoFacesGiveTwoParts) {
  const Topology topo = build(fixtures::grid_plane(1, 1));
  RunContext run;
  const std::vector<FaceIndex> faces = {0, 1};
  auto parts = split_chart(topo, faces, run);
  ASSERT_TRUE(parts);
  EXPECT_EQ(*parts, (std::vector<std::vector<FaceIndex>>{{0}, {1}}));
}

TEST(SplitChart, RejectsBadInput) {
  TriangleMesh mesh = fixtures::grid_plane(2, 2);
  mesh.triangles.push_back({0, 1, 2});  // collinear
  const Topology topo = build(mesh);
  RunContext run;
  for (const std::vector<FaceIndex>& faces : {std::vector<FaceIndex>{0}, std::vector<FaceIndex>{0, 1, 1},
                                              std::vector<FaceIndex>{0, 99}, std::vector<FaceIndex>{0, 8}}) {
    auto parts = split_chart(topo, faces, run);
    ASSERT_FALSE(parts);
    EXPECT_EQ(parts.error().code, Errc::invalid_argument);
  }
}

TEST(SplitChart, IsDeterministic) {
  const Topology topo = build(fixtures::hemisphere(8, 20));
  RunContext run;
  const auto faces = all_faces(topo);
  EXPECT_EQ(*split_chart(topo, faces, run), *split_chart(topo, faces, run));
}

}  // namespace
}  // namespace unfold
