// The boundary certificate must never vouch for a chart that overlaps (the exact pair search is the referee),
// and should vouch for the clean charts the pipeline makes, straight-sided and holed ones included.
#include "metrics/boundary_certificate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "metrics/overlap_search.h"

namespace unfold {
namespace {

using metrics_detail::boundary_at_one_uv_proves_no_overlap;
using metrics_detail::boundary_proves_no_overlap;

struct FlatChart {
  std::vector<Triangle> triangles;
  std::vector<Eigen::Vector2d> uv;
};

// A (cols x rows) grid whose vertex (i, j) sits at place(i / cols, j / rows), counter-clockwise triangles
// when place keeps the orientation.
template <class Place>
FlatChart grid(int cols, int rows, Place place) {
  FlatChart c;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= cols; ++i) c.uv.push_back(place(double(i) / cols, double(j) / rows));
  const auto at = [&](int i, int j) { return VertexIndex(j * (cols + 1) + i); };
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      c.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      c.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return c;
}

// A strip wound `turns` times counter-clockwise around the origin (radii 2 down to 1, drifting outwards by
// 0.05 over its length): it overlaps itself beyond one turn.
FlatChart spiral(double turns, int cols = 96, int rows = 4) {
  return grid(cols, rows, [turns](double s, double t) {
    const double angle = 2 * std::numbers::pi * turns * s, r = 2.0 - t + 0.05 * s;
    return Eigen::Vector2d(r * std::cos(angle), r * std::sin(angle));
  });
}

std::uint64_t overlapping_pairs(const FlatChart& c) {
  std::vector<metrics_detail::UvCorners> tris;
  for (const Triangle& t : c.triangles) tris.push_back({c.uv[t[0]], c.uv[t[1]], c.uv[t[2]]});
  auto found = metrics_detail::find_overlapping_pairs(tris, {}, nullptr);
  EXPECT_TRUE(found);
  return found ? found->pairs : 0;
}

TEST(BoundaryCertificate, VouchesForAStraightSidedGrid) {
  const FlatChart c = grid(12, 7, [](double s, double t) { return Eigen::Vector2d(3 * s, t); });
  EXPECT_TRUE(boundary_proves_no_overlap(c.triangles, c.uv, true));
  EXPECT_FALSE(boundary_proves_no_overlap(c.triangles, c.uv, false)) << "no loop winds clockwise";
}

TEST(BoundaryCertificate, VouchesForAnAnnulusButNotForAStripPastOneTurn) {
  for (const double turns : {0.5, 0.9, 0.99, 1.02, 1.3, 2.5}) {
    const FlatChart c = spiral(turns);
    const bool vouched = boundary_proves_no_overlap(c.triangles, c.uv, true);
    const std::uint64_t pairs = overlapping_pairs(c);
    EXPECT_EQ(vouched, turns < 1.0) << turns;
    if (vouched) {
      EXPECT_EQ(pairs, 0u) << turns;
    }
    if (turns > 1.0) {
      EXPECT_GT(pairs, 0u) << turns;
    }
  }
  // A closed annulus (the strip's ends welded): two loops, the outer counter-clockwise, the hole clockwise.
  FlatChart ring = grid(64, 3, [](double s, double t) {
    const double angle = 2 * std::numbers::pi * s;
    return Eigen::Vector2d((2 - t) * std::cos(angle), (2 - t) * std::sin(angle));
  });
  for (Triangle& t : ring.triangles)
    for (VertexIndex& v : t)
      if (v % 65 == 64) v -= 64;
  EXPECT_TRUE(boundary_proves_no_overlap(ring.triangles, ring.uv, true));
}

// Several charts in one layout: side by side, or one in another's hole, nothing is covered twice.
TEST(BoundaryCertificate, VouchesForChartsApartAndForAChartInAHole) {
  FlatChart ring = grid(48, 2, [](double s, double t) {  // radii 2 down to 1, a hole of radius 1
    const double angle = 2 * std::numbers::pi * s;
    return Eigen::Vector2d((2 - t) * std::cos(angle), (2 - t) * std::sin(angle));
  });
  for (Triangle& t : ring.triangles)
    for (VertexIndex& v : t)
      if (v % 49 == 48) v -= 48;
  const auto add = [](FlatChart& to, const FlatChart& chart, Eigen::Vector2d shift) {
    const auto base = static_cast<VertexIndex>(to.uv.size());
    for (const auto& p : chart.uv) to.uv.push_back(p + shift);
    for (Triangle t : chart.triangles) to.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  };
  const FlatChart square = grid(4, 4, [](double s, double t) { return Eigen::Vector2d(s - 0.5, t - 0.5); });
  FlatChart apart = ring, in_hole = ring, on_ring = ring;
  add(apart, square, {5, 0});
  add(in_hole, square, {0, 0});
  add(on_ring, square, {1.5, 0});  // on the ring itself: it crosses the ring's outline and hole
  EXPECT_TRUE(boundary_proves_no_overlap(apart.triangles, apart.uv, true));
  EXPECT_TRUE(boundary_proves_no_overlap(in_hole.triangles, in_hole.uv, true));
  EXPECT_EQ(overlapping_pairs(in_hole), 0u);
  EXPECT_FALSE(boundary_proves_no_overlap(on_ring.triangles, on_ring.uv, true));
  EXPECT_GT(overlapping_pairs(on_ring), 0u);
}

TEST(BoundaryCertificate, NeverVouchesForAChartInsideAnother) {
  // Two separate triangles, the small one inside the big one: no boundary crossing, but two outer loops.
  FlatChart c;
  c.uv = {{0, 0}, {10, 0}, {0, 10}, {1, 1}, {2, 1}, {1, 2}};
  c.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_FALSE(boundary_proves_no_overlap(c.triangles, c.uv, true));
  EXPECT_GT(overlapping_pairs(c), 0u);
}

TEST(BoundaryCertificate, LeavesNonManifoldAndTouchingCasesToTheSearch) {
  // Two triangles meeting at one vertex (a bowtie): two boundary edges leave it.
  FlatChart bowtie;
  bowtie.uv = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  bowtie.triangles = {{0, 1, 2}, {0, 3, 4}};
  EXPECT_FALSE(boundary_proves_no_overlap(bowtie.triangles, bowtie.uv, true));
  // A strip of exactly one turn: its two ends (different vertices at the same UVs) touch along an edge.
  FlatChart touching = grid(32, 2, [](double s, double t) {
    const double angle = 2 * std::numbers::pi * s;
    return Eigen::Vector2d((2 - t) * std::cos(angle), (2 - t) * std::sin(angle));
  });
  for (std::size_t v = 32; v < touching.uv.size(); v += 33) touching.uv[v] = touching.uv[v - 32];
  EXPECT_EQ(overlapping_pairs(touching), 0u);
  EXPECT_FALSE(boundary_proves_no_overlap(touching.triangles, touching.uv, true));
  // An edge used twice in one direction.
  FlatChart doubled = grid(2, 2, [](double s, double t) { return Eigen::Vector2d(s, t); });
  doubled.triangles.push_back(doubled.triangles.front());
  EXPECT_FALSE(boundary_proves_no_overlap(doubled.triangles, doubled.uv, true));
}

// The turns of jittered_spiral(seed): 0.6 .. 1.07 over seeds 0 .. 39, the last few past one turn (they
// overlap).
double jittered_turns(int seed) { return 0.6 + 0.012 * seed; }

// A 48 x 3 spiral of jittered_turns(seed) with a random-looking but deterministic jitter of its vertices,
// kept flip-free by its size.
FlatChart jittered_spiral(int seed) {
  FlatChart c = spiral(jittered_turns(seed), 48, 3);
  for (std::size_t v = 0; v < c.uv.size(); ++v) {
    const double phase = 12.9898 * double(v) + 78.233 * seed;
    c.uv[v] += 0.004 * Eigen::Vector2d(std::sin(phase), std::cos(1.7 * phase));
  }
  return c;
}

// A proof's answer for (a chart made from) jittered_spiral(seed), checked: the exact search finds nothing
// where it vouches, and it never vouches past one turn.
bool checked(bool proved, const FlatChart& c, int seed) {
  if (proved) {
    EXPECT_EQ(overlapping_pairs(c), 0u) << seed;
  }
  if (jittered_turns(seed) > 1.02) {
    EXPECT_FALSE(proved) << seed;
  }
  return proved;
}

TEST(BoundaryCertificate, AgreesWithTheExactSearchOnJitteredCharts) {
  // Random-looking but deterministic jitter of a disc's vertices, kept flip-free by its size: whenever the
  // certificate vouches, the exact search finds nothing.
  int vouched = 0;
  for (int seed = 0; seed < 40; ++seed) {
    const FlatChart c = jittered_spiral(seed);
    vouched += checked(boundary_proves_no_overlap(c.triangles, c.uv, true), c, seed);
  }
  EXPECT_GT(vouched, 25);
}

// grid(cols, rows, ...)'s chart with the vertices of grid column `column` copied, the cells right of it on
// the copies: an input split for its normals along a crease gives a chart two vertices at each point of it,
// at one UV.
FlatChart split_at_column(FlatChart c, int cols, int rows, int column) {
  std::vector<VertexIndex> copy(c.uv.size(), kNone);
  for (int j = 0; j <= rows; ++j) {
    const auto v = VertexIndex(j * (cols + 1) + column);
    copy[v] = VertexIndex(c.uv.size());
    c.uv.push_back(c.uv[v]);
  }
  for (std::size_t t = 0; t < c.triangles.size(); ++t)  // two triangles per cell, row by row
    if (static_cast<int>(t / 2) % cols >= column)
      for (VertexIndex& v : c.triangles[t])
        if (copy[v] != kNone) v = copy[v];
  return c;
}

TEST(BoundaryCertificate, MergedAtOneUvVouchesForAChartSplitAlongACrease) {
  const FlatChart c =
      split_at_column(grid(12, 7, [](double s, double t) { return Eigen::Vector2d(3 * s, t); }), 12, 7, 5);
  EXPECT_FALSE(boundary_proves_no_overlap(c.triangles, c.uv, true))
      << "by index: a boundary along the crease";
  EXPECT_TRUE(boundary_at_one_uv_proves_no_overlap(c.triangles, c.uv, true));
  EXPECT_EQ(overlapping_pairs(c), 0u);
}

TEST(BoundaryCertificate, MergedAtOneUvAgreesWithTheExactSearchOnSplitSpirals) {
  // The jittered spirals, split along a crease: merged, the proof vouches for most of them, never for one
  // that overlaps (past one turn, or a chart stacked on its copy).
  int vouched = 0;
  for (int seed = 0; seed < 40; ++seed) {
    const FlatChart c = split_at_column(jittered_spiral(seed), 48, 3, 7 + seed % 30);
    vouched += checked(boundary_at_one_uv_proves_no_overlap(c.triangles, c.uv, true), c, seed);
    FlatChart stacked = c;
    const auto base = VertexIndex(c.uv.size());
    stacked.uv.insert(stacked.uv.end(), c.uv.begin(), c.uv.end());
    for (const Triangle& t : c.triangles)
      stacked.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    EXPECT_FALSE(boundary_at_one_uv_proves_no_overlap(stacked.triangles, stacked.uv, true)) << seed;
  }
  EXPECT_GT(vouched, 25);
}

}  // namespace
}  // namespace unfold
