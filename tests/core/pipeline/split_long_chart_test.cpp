// Long thin charts cut across their length: pieces short enough, every face once, UVs untouched, every piece
// a disc (checked here independently: connected, one boundary loop, V - E + F = 1); and a thin capped
// cylinder packs densely through the whole pipeline.
#include "pipeline/split_long_chart.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>

#include <gtest/gtest.h>

#include "metrics/metrics.h"
#include "pack/min_area_box.h"
#include "pipeline/atlas_builder.h"

namespace unfold {
namespace {

// A flat chart made of unit cells (i, j) of a lattice (cell size dx x dy), each two CCW triangles, vertices
// shared between cells; UV = the (x, y) position, as the flattening of a flat strip would give.
FlatChart cells_chart(const std::set<std::pair<int, int>>& cells, double dx = 1.0, double dy = 1.0) {
  FlatChart flat;
  std::map<std::pair<int, int>, VertexIndex> vertex;
  auto at = [&](int i, int j) {
    auto [it, added] = vertex.try_emplace({i, j}, VertexIndex(flat.chart.positions.size()));
    if (added) {
      flat.chart.positions.emplace_back(i * dx, j * dy, 0.0);
      flat.chart.to_mesh_vertex.push_back(it->second);
      flat.uv.uv.emplace_back(i * dx, j * dy);
    }
    return it->second;
  };
  for (const auto& [i, j] : cells) {
    const VertexIndex a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
    for (const Triangle& t : {Triangle{a, b, c}, Triangle{a, c, d}}) {
      flat.chart.to_mesh_face.push_back(FaceIndex(flat.chart.triangles.size()));
      flat.chart.triangles.push_back(t);
    }
  }
  return flat;
}

std::set<std::pair<int, int>> rectangle(int x0, int y0, int w, int h) {
  std::set<std::pair<int, int>> cells;
  for (int i = x0; i < x0 + w; ++i)
    for (int j = y0; j < y0 + h; ++j) cells.insert({i, j});
  return cells;
}

double piece_aspect(const FlatChart& piece) {
  std::vector<Eigen::Vector2d> points;
  for (const Triangle& t : piece.chart.triangles)
    for (VertexIndex v : t) points.push_back(piece.uv.uv[v]);
  return min_box_aspect(points);
}

// Connected through shared edges, exactly one boundary loop, Euler characteristic 1.
bool independent_disc_check(const Chart& chart) {
  std::map<std::pair<VertexIndex, VertexIndex>, int> directed;
  std::set<VertexIndex> vertices;
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      ++directed[{t[k], t[(k + 1) % 3]}];
      vertices.insert(t[k]);
    }
  std::set<std::pair<VertexIndex, VertexIndex>> edges;
  std::map<VertexIndex, std::vector<VertexIndex>> boundary_next;
  for (const auto& [e, n] : directed) {
    if (n != 1) return false;
    edges.insert({std::min(e.first, e.second), std::max(e.first, e.second)});
    if (!directed.contains({e.second, e.first})) boundary_next[e.first].push_back(e.second);
  }
  const long long euler = (long long)vertices.size() - (long long)edges.size() + (long long)chart.triangles.size();
  if (euler != 1 || boundary_next.empty()) return false;
  for (const auto& [v, next] : boundary_next)
    if (next.size() != 1) return false;  // pinched
  std::size_t loop = 0;
  VertexIndex v = boundary_next.begin()->first;
  do {
    v = boundary_next.at(v).front();
    ++loop;
  } while (v != boundary_next.begin()->first && loop <= boundary_next.size());
  if (loop != boundary_next.size()) return false;  // several loops
  // Connectivity through shared vertices of edge-adjacent triangles (a flood over edges).
  std::map<std::pair<VertexIndex, VertexIndex>, std::vector<std::size_t>> by_edge;
  for (std::size_t t = 0; t < chart.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = chart.triangles[t][k], b = chart.triangles[t][(k + 1) % 3];
      by_edge[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  std::vector<char> seen(chart.triangles.size(), 0);
  std::vector<std::size_t> stack = {0};
  seen[0] = 1;
  std::size_t reached = 1;
  while (!stack.empty()) {
    const std::size_t t = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = chart.triangles[t][k], b = chart.triangles[t][(k + 1) % 3];
      for (std::size_t u : by_edge[{std::min(a, b), std::max(a, b)}])
        if (!seen[u]) seen[u] = 1, ++reached, stack.push_back(u);
    }
  }
  return reached == chart.triangles.size();
}

// Every face of `whole` in exactly one piece, with the same corners, positions and UVs.
void expect_exact_cover(const FlatChart& whole, const std::vector<FlatChart>& pieces) {
  std::vector<int> seen(whole.chart.triangles.size(), 0);
  for (const FlatChart& piece : pieces) {
    ASSERT_EQ(piece.uv.uv.size(), piece.chart.positions.size());
    for (std::size_t t = 0; t < piece.chart.triangles.size(); ++t) {
      const FaceIndex f = piece.chart.to_mesh_face[t];
      ASSERT_LT(f, seen.size());
      ++seen[f];
      for (int k = 0; k < 3; ++k) {
        const VertexIndex p = piece.chart.triangles[t][k], w = whole.chart.triangles[f][k];
        EXPECT_EQ(piece.uv.uv[p], whole.uv.uv[w]);
        EXPECT_EQ(piece.chart.positions[p], whole.chart.positions[w]);
        EXPECT_EQ(piece.chart.to_mesh_vertex[p], whole.chart.to_mesh_vertex[w]);
      }
    }
  }
  for (int n : seen) EXPECT_EQ(n, 1);
}

TEST(SplitLongChart, LongStripBecomesShortDiscs) {
  const FlatChart strip = cells_chart(rectangle(0, 0, 200, 2));
  ASSERT_NEAR(piece_aspect(strip), 100.0, 1e-9);
  const std::vector<FlatChart> pieces = split_long_chart(strip, {.max_aspect = 8.0});
  EXPECT_EQ(pieces.size(), 10u);  // sqrt(100): ten pieces of aspect 10 stack into a square
  expect_exact_cover(strip, pieces);
  for (const FlatChart& piece : pieces) {
    EXPECT_TRUE(independent_disc_check(piece.chart));
    EXPECT_LE(piece_aspect(piece), 10.0 + 1.0 / 2.0);  // one cell (1 long, the strip 2 wide) of slack
  }
}

TEST(SplitLongChart, ZeroNeverCutsAndShortChartsStayWhole) {
  const FlatChart strip = cells_chart(rectangle(0, 0, 200, 2));
  const std::vector<FlatChart> kept = split_long_chart(strip, {.max_aspect = 0.0});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].chart.triangles, strip.chart.triangles);
  EXPECT_EQ(kept[0].uv.uv, strip.uv.uv);
  EXPECT_EQ(split_long_chart(cells_chart(rectangle(0, 0, 14, 2)), {.max_aspect = 8.0}).size(), 1u);
  EXPECT_GT(split_long_chart(cells_chart(rectangle(0, 0, 18, 2)), {.max_aspect = 8.0}).size(), 1u);
}

// A rectangle (it fills its box) lies flush along a row of the atlas: cut only when longer than
// rectangle_min_length. An L fills little of its box and is cut from min_length on, as before.
TEST(SplitLongChart, RectanglesAreCutOnlyAboveTheirOwnLength) {
  const FlatChart strip = cells_chart(rectangle(0, 0, 200, 2));
  const LongChartOptions options{.max_aspect = 8.0, .min_length = 50.0, .rectangle_min_length = 250.0};
  EXPECT_EQ(split_long_chart(strip, options).size(), 1u);
  LongChartOptions shorter = options;
  shorter.rectangle_min_length = 150.0;
  EXPECT_EQ(split_long_chart(strip, shorter).size(), 10u);
  std::set<std::pair<int, int>> cells = rectangle(0, 0, 200, 2);
  cells.merge(rectangle(0, 2, 2, 20));
  EXPECT_GT(split_long_chart(cells_chart(cells), options).size(), 1u);
}

TEST(SplitLongChart, LShapedStripGivesDiscsCoveringEveryFace) {
  std::set<std::pair<int, int>> cells = rectangle(0, 0, 200, 2);
  cells.merge(rectangle(0, 2, 2, 20));  // a short arm up at one end: box about 200 x 22
  const FlatChart l_shape = cells_chart(cells);
  ASSERT_GT(piece_aspect(l_shape), 8.0);
  const std::vector<FlatChart> pieces = split_long_chart(l_shape, {.max_aspect = 8.0});
  EXPECT_GT(pieces.size(), 1u);
  expect_exact_cover(l_shape, pieces);
  for (const FlatChart& piece : pieces) EXPECT_TRUE(independent_disc_check(piece.chart));
}

TEST(SplitLongChart, BandCrossingBothArmsOfAHairpinGivesOnePiecePerArm) {
  // Two arms 200 x 2, joined at the right end: every band away from that end holds two separate pieces.
  std::set<std::pair<int, int>> cells = rectangle(0, 0, 200, 2);
  cells.merge(rectangle(0, 4, 200, 2));
  cells.merge(rectangle(198, 2, 2, 2));
  const FlatChart hairpin = cells_chart(cells);
  const std::vector<FlatChart> pieces = split_long_chart(hairpin, {.max_aspect = 8.0});
  expect_exact_cover(hairpin, pieces);
  for (const FlatChart& piece : pieces) EXPECT_TRUE(independent_disc_check(piece.chart));
  // Each arm alone is a strip of aspect 100: no piece may span both (its box would be 6 high).
  for (const FlatChart& piece : pieces) {
    double lo = INFINITY, hi = -INFINITY;
    for (const Eigen::Vector2d& uv : piece.uv.uv) lo = std::min(lo, uv.x()), hi = std::max(hi, uv.x());
    double ylo = INFINITY, yhi = -INFINITY;
    for (const Eigen::Vector2d& uv : piece.uv.uv) ylo = std::min(ylo, uv.y()), yhi = std::max(yhi, uv.y());
    if (hi < 190.0) {
      EXPECT_LE(yhi - ylo, 2.0);
    }
  }
}

TEST(SplitLongChart, SameInputSamePieces) {
  const FlatChart strip = cells_chart(rectangle(0, 0, 300, 3), 0.5, 0.3);
  const auto a = split_long_chart(strip, {.max_aspect = 6.0});
  const auto b = split_long_chart(strip, {.max_aspect = 6.0});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].chart.triangles, b[i].chart.triangles);
    EXPECT_EQ(a[i].chart.to_mesh_face, b[i].chart.to_mesh_face);
  }
  // Ordered along the strip: each piece's first face lies before the next piece's.
  for (std::size_t i = 1; i < a.size(); ++i) EXPECT_LT(a[i - 1].chart.to_mesh_face[0], a[i].chart.to_mesh_face[0]);
}

// A closed cylinder of radius r and height h: `around` segments, `along` rings of quads, fan caps.
TriangleMesh capped_cylinder(int around, int along, double r, double h) {
  TriangleMesh mesh;
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double a = 2.0 * std::numbers::pi * i / around;
      mesh.positions.emplace_back(r * std::cos(a), r * std::sin(a), h * j / along);
    }
  auto v = [&](int i, int j) { return VertexIndex(j * around + i % around); };
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      mesh.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      mesh.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  const VertexIndex bottom = VertexIndex(mesh.positions.size());
  mesh.positions.emplace_back(0.0, 0.0, 0.0);
  const VertexIndex top = VertexIndex(mesh.positions.size());
  mesh.positions.emplace_back(0.0, 0.0, h);
  for (int i = 0; i < around; ++i) {
    mesh.triangles.push_back({bottom, v(i + 1, 0), v(i, 0)});
    mesh.triangles.push_back({top, v(i, along), v(i + 1, along)});
  }
  return mesh;
}

AtlasMetrics measure(const TriangleMesh& mesh, const PrimitiveAtlas& atlas) {
  UvLayout layout{mesh.positions, mesh.triangles, atlas.uv.corner_uv, {}, true};
  RunContext run;
  auto metrics = measure_atlas(layout, MetricsOptions{}, run);
  EXPECT_TRUE(metrics) << metrics.error().message;
  return metrics ? *metrics : AtlasMetrics{};
}

TEST(SplitLongChart, ThinCylinderPacksDenselyThroughThePipeline) {
  const TriangleMesh mesh = capped_cylinder(32, 200, 0.05, 10.0);
  JobOptions options;
  RunContext run;
  StageTimes times;
  auto atlas = build_atlas(mesh, options, run, times);
  ASSERT_TRUE(atlas) << atlas.error().message;
  EXPECT_GT(atlas->gate.split_long, 0u);
  const AtlasMetrics cut = measure(mesh, *atlas);
  EXPECT_EQ(cut.flipped, 0u);
  EXPECT_EQ(cut.overlapping_pairs, 0u);
  EXPECT_GE(cut.packing_efficiency, 0.4);

  auto again = build_atlas(mesh, options, run, times);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->uv.corner_uv, atlas->uv.corner_uv);

  options.gate.max_chart_aspect = 0.0;  // the long strip kept whole: one scale for all leaves the square empty
  auto whole = build_atlas(mesh, options, run, times);
  ASSERT_TRUE(whole);
  EXPECT_EQ(whole->gate.split_long, 0u);
  EXPECT_LT(measure(mesh, *whole).packing_efficiency, 0.1);
  std::printf("thin cylinder packing: %.3f cut (%llu charts), %.3f whole\n", cut.packing_efficiency,
              (unsigned long long)atlas->gate.charts_final, measure(mesh, *whole).packing_efficiency);
}

}  // namespace
}  // namespace unfold
