#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <thread>

#include "layouts.h"
#include "metrics/metrics.h"
#include "metrics/metrics_json.h"
#include "metrics/overlap_search.h"
#include "metrics/page_raster.h"
#include "metrics/uv_triangle.h"
#include "pool/thread_pool.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

using test_layouts::concat;
using test_layouts::mapped;
using test_layouts::single_triangle;

AtlasMetrics measure(const UvLayout& layout, MetricsOptions options = {}) {
  RunContext run;
  auto m = measure_atlas(layout, options, run);
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().message);
  return m ? *m : AtlasMetrics{};
}

Eigen::Vector2d xy(const Eigen::Vector3d& p) { return {p.x(), p.y()}; }

//! A rectangle of texels [x0, x1] x [y0, y1] at `resolution`, as its own chart (apart in 3D by `z`).
UvLayout texel_rectangle(double resolution, double x0, double x1, double y0, double y1, double z) {
  UvLayout out = mapped(fixtures::grid_plane(1, 1), [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d((x0 + (x1 - x0) * p.x()) / resolution, (y0 + (y1 - y0) * p.y()) / resolution);
  });
  for (auto& p : out.positions) p.z() += z;
  return out;
}

TEST(MeasureAtlas, IsometricRightTriangleIsUndistorted) {
  const auto m = measure(single_triangle({0, 0}, {1, 0}, {0, 1}));
  EXPECT_EQ(m.triangles, 1u);
  EXPECT_EQ(m.charts, 1u);
  EXPECT_EQ(m.flipped, 0u);
  EXPECT_NEAR(m.stretch_l2, 1.0, 1e-12);
  EXPECT_NEAR(m.stretch_linf, 1.0, 1e-12);
  EXPECT_NEAR(m.qc_mean, 1.0, 1e-12);
  EXPECT_NEAR(m.qc_max, 1.0, 1e-12);
  EXPECT_NEAR(m.angle_error_mean_deg, 0.0, 1e-9);
  EXPECT_NEAR(m.area_distortion, 0.0, 1e-12);
  EXPECT_NEAR(m.uv_area, 0.5, 1e-15);
  EXPECT_NEAR(m.packing_efficiency, 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(m.fraction_inside, 1.0);
  // texels per unit = R * sqrt(A2 / A3) = R for an isometry
  EXPECT_NEAR(m.texels_per_unit, 1024.0, 1e-9);
}

TEST(MeasureAtlas, ScaledByTwoInU) {
  // UV -> 3D: S_s = (1/2, 0, 0), S_t = (0, 1, 0): a = 1/4, c = 1, b = 0 -> Γ² = 1, γ² = 1/4.
  // Normalisation Σ|A2| = ΣA3 multiplies squares by k = |A2|/A3 = 2: Γ² = 2, γ² = 1/2.
  const auto m = measure(single_triangle({0, 0}, {2, 0}, {0, 1}));
  EXPECT_NEAR(m.stretch_l2, std::sqrt((2.0 + 0.5) / 2.0), 1e-12);
  EXPECT_NEAR(m.stretch_linf, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.qc_mean, 2.0, 1e-12);
  EXPECT_NEAR(m.qc_p95, 2.0, 1e-12);
  // angles 90/45/45 become 90/atan(1/2)/atan(2)
  const double e = (std::abs(45 - std::atan(0.5) * 180 / std::numbers::pi) +
                    std::abs(45 - std::atan(2.0) * 180 / std::numbers::pi)) /
                   3;
  EXPECT_NEAR(m.angle_error_mean_deg, e, 1e-9);
  EXPECT_EQ(m.uv_vertices, 3u);
  EXPECT_EQ(m.uv_inside, 2u);  // (2, 0) is outside the unit square
  EXPECT_DOUBLE_EQ(m.packing_efficiency, 0.0);
  EXPECT_NEAR(m.fraction_inside, 2.0 / 3.0, 1e-15);
  ASSERT_EQ(m.chart_metrics.size(), 1u);
  EXPECT_NEAR(m.chart_metrics[0].stretch_l2, std::sqrt(1.25), 1e-12);
  EXPECT_NEAR(m.chart_metrics[0].stretch_linf, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.chart_metrics[0].qc_mean, 2.0, 1e-12);
  EXPECT_NEAR(m.chart_metrics[0].texel_density, 1024 * std::sqrt(2.0),
              1e-9);  // sqrt(A2 / A3) = sqrt(1 / 0.5)
}

TEST(MeasureAtlas, OverlappingPairIsCounted) {
  const auto a = single_triangle({0, 0}, {1, 0}, {0, 1});
  const auto b = single_triangle({0.2, 0.2}, {1.2, 0.2}, {0.2, 1.2});
  const auto m = measure(concat(a, b));
  EXPECT_EQ(m.charts, 2u);
  EXPECT_EQ(m.overlapping_pairs, 1u);
}

TEST(MeasureAtlas, TouchingAlongAnEdgeIsNoOverlap) {
  const auto a = single_triangle({0, 0}, {1, 0}, {0, 1});
  const auto b = single_triangle({1, 0}, {1, 1}, {0, 1});
  const auto m = measure(concat(a, b));
  EXPECT_EQ(m.charts, 2u);  // separate vertices in 3D: not welded
  EXPECT_EQ(m.overlapping_pairs, 0u);
  // touching at a vertex, and a sliver thinner than the tolerance
  const auto c = single_triangle({1, 1}, {2, 1}, {1, 2});
  const auto d = single_triangle({0, 1 - 1e-9}, {1, 1 - 1e-9}, {0, 2});
  EXPECT_EQ(measure(concat(concat(a, c), d)).overlapping_pairs, 0u);
}

//! The 8 x 8 grid over [0, 1]^2 mapped by xy, with the triangles right of its middle column on copies of
//! their vertices there: an input split for its normals along a crease has two vertices at one point, and
//! one chart gives both the same UV.
UvLayout grid_split_down_the_middle() {
  UvLayout l = mapped(fixtures::grid_plane(8, 8), xy);
  const std::size_t vertices = l.positions.size();
  std::vector<VertexIndex> copy(vertices, 0);
  for (std::size_t v = 0; v < vertices; ++v)
    if (std::abs(l.positions[v].x() - 0.5) < 1e-12)
      copy[v] = static_cast<VertexIndex>(l.positions.size()), l.positions.push_back(l.positions[v]);
  for (std::size_t t = 0; t < l.triangles.size(); ++t) {
    const double cx = (l.corner_uv[3 * t].x() + l.corner_uv[3 * t + 1].x() + l.corner_uv[3 * t + 2].x()) / 3;
    if (cx > 0.5)
      for (VertexIndex& v : l.triangles[t])
        if (copy[v] != 0) v = copy[v];
  }
  return l;
}

TEST(MeasureAtlas, ACreaseSplitInsideAChartNeedsNoExactSearch) {
  // The boundary proves it free of overlaps once the copies at one UV are one vertex: with a cap of one
  // exact test, a search would have stopped short and said so.
  MetricsOptions one_test;
  one_test.max_pair_tests = 1;
  const auto m = measure(grid_split_down_the_middle(), one_test);
  EXPECT_EQ(m.overlapping_pairs, 0u);
  EXPECT_FALSE(m.overlaps_truncated);
}

TEST(MeasureAtlas, AChartStackedOnItsCopyStillOverlaps) {
  // Every corner of the copy lies at a UV of the original, on other vertices: merged by UV, every edge is
  // used twice one way, which the proof leaves to the exact search. Each triangle overlaps its own copy.
  const UvLayout chart = grid_split_down_the_middle();
  const auto m = measure(concat(chart, chart));
  EXPECT_EQ(m.overlapping_pairs, chart.triangles.size());
  EXPECT_FALSE(m.overlaps_truncated);
}

TEST(MeasureAtlas, FlippedTriangleInAChartOfThree) {
  // three triangles sharing edges; vertex 4's UV is folded back across edge 1-3.
  UvLayout l;
  l.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 0.5, 0}};
  l.triangles = {{0, 1, 2}, {1, 3, 2}, {1, 4, 3}};
  for (const auto& t : l.triangles)
    for (auto v : t) l.corner_uv.push_back(v == 4 ? Eigen::Vector2d(0.5, 0.5) : xy(l.positions[v]));
  const auto m = measure(l);
  EXPECT_EQ(m.charts, 1u);
  EXPECT_EQ(m.flipped, 1u);
  EXPECT_EQ(m.overlapping_pairs, 1u);  // the fold covers triangle (1, 3, 2); it only touches (0, 1, 2)
  ASSERT_EQ(m.chart_metrics.size(), 1u);
  EXPECT_EQ(m.chart_metrics[0].flipped, 1u);
  EXPECT_EQ(m.chart_metrics[0].triangles, 3u);
}

TEST(MeasureAtlas, ChartsOfTwoSeparatedSquares) {
  const auto sq = fixtures::grid_plane(2, 2);
  const auto left =
      mapped(sq, [](const Eigen::Vector3d& p) { return Eigen::Vector2d(0.4 * p.x(), 0.4 * p.y()); });
  auto right =
      mapped(sq, [](const Eigen::Vector3d& p) { return Eigen::Vector2d(0.5 + 0.4 * p.x(), 0.4 * p.y()); });
  for (auto& p : right.positions) p.x() += 5;  // elsewhere in 3D, else every edge would be a seam
  const auto m = measure(concat(left, right));
  EXPECT_EQ(m.charts, 2u);
  EXPECT_EQ(m.overlapping_pairs, 0u);
  EXPECT_EQ(m.flipped, 0u);
  EXPECT_NEAR(m.seam_length, 0.0, 1e-15);  // no shared edges at all: only boundaries
  // packing: 2 charts of 0.4 x 0.4 inside the unit square
  EXPECT_NEAR(m.uv_area, 0.32, 1e-12);
  EXPECT_NEAR(m.packing_efficiency, 0.32, 1e-12);
  EXPECT_NEAR(m.stretch_l2, 1.0, 1e-12);
  EXPECT_NEAR(m.texel_density_cv, 0.0, 1e-12);
  ASSERT_EQ(m.chart_metrics.size(), 2u);
  EXPECT_NEAR(m.chart_metrics[1].texel_density, 1024 * 0.4, 1e-9);
  EXPECT_NEAR(m.chart_metrics[0].area_uv, 0.16, 1e-12);
  // the same two squares at the same 3D place: welded by position, every edge with 2 triangles is a seam
  // (the 2x2 grid has 4 interior axis edges of length 1/2 and 4 diagonals of length sqrt(2)/2, and its 8
  // boundary edges become shared by the two copies)
  const auto stacked = measure(concat(left, mapped(sq, [](const Eigen::Vector3d& p) {
                                        return Eigen::Vector2d(0.5 + 0.4 * p.x(), 0.4 * p.y());
                                      })));
  EXPECT_EQ(stacked.charts, 2u);
  EXPECT_NEAR(stacked.seam_length, 4 * 0.5 + 4 * std::sqrt(0.5) + 8 * 0.5, 1e-12);
}

TEST(MeasureAtlas, SquareSplitByAUvSeam) {
  // 2 x 1 quads over [0,2] x [0,1]: the right quad's UVs are shifted, so the middle edge (length 1) is a
  // seam.
  const auto mesh = fixtures::grid_plane(2, 1, 2.0, 1.0);
  UvLayout l{mesh.positions, mesh.triangles, {}};
  for (const auto& t : mesh.triangles) {
    const double cx = (mesh.positions[t[0]].x() + mesh.positions[t[1]].x() + mesh.positions[t[2]].x()) / 3;
    for (auto v : t) {
      const auto& p = mesh.positions[v];
      l.corner_uv.push_back(cx > 1 ? Eigen::Vector2d(0.25 * p.x() + 0.1, 0.25 * p.y())
                                   : Eigen::Vector2d(0.25 * p.x(), 0.25 * p.y()));
    }
  }
  const auto m = measure(l);
  EXPECT_EQ(m.charts, 2u);
  EXPECT_NEAR(m.seam_length, 1.0, 1e-12);
  EXPECT_NEAR(m.seam_normalized, 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(m.overlapping_pairs, 0u);
  // the same mesh with continuous UVs: one chart, no seam
  const auto joined = measure(
      mapped(mesh, [](const Eigen::Vector3d& p) { return Eigen::Vector2d(0.25 * p.x(), 0.25 * p.y()); }));
  EXPECT_EQ(joined.charts, 1u);
  EXPECT_NEAR(joined.seam_length, 0.0, 1e-15);
  EXPECT_EQ(joined.uv_vertices, 6u);  // welded vertices with one UV each
}

// Charts join across an edge whose ends share a position but not a UV (metrics/measure.cpp: label_charts
// finds each edge from its lower position, and this one has a single position): two triangles, zero-area in
// 3D, on either side of such an edge are one chart, and two once one side's UV moves.
TEST(MeasureAtlas, ChartsJoinAcrossAnEdgeOfZeroLength) {
  const std::vector<Eigen::Vector3d> positions = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
  UvLayout l{positions,
             {{0, 1, 2}, {1, 0, 3}},
             {{0.1, 0.1}, {0.2, 0.1}, {0.15, 0.3}, {0.2, 0.1}, {0.1, 0.1}, {0.15, 0.0}}};
  const AtlasMetrics joined = measure(l);
  EXPECT_EQ(joined.charts, 1u);
  l.corner_uv[3] = {0.5, 0.5};  // the second triangle's copy of vertex 1 elsewhere
  const AtlasMetrics split = measure(l);
  EXPECT_EQ(split.charts, 2u);
}

TEST(MeasureAtlas, PerTriangleChartsOfAGrid) {
  // every triangle its own chart (duplicated UVs with small offsets): seams are all interior edges.
  const auto mesh = fixtures::grid_plane(3, 3);
  UvLayout l{mesh.positions, mesh.triangles, {}};
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (auto v : mesh.triangles[t])
      l.corner_uv.push_back(0.1 * xy(mesh.positions[v]) + Eigen::Vector2d(0.12 * (t % 6), 0.12 * (t / 6)));
  const auto m = measure(l);
  EXPECT_EQ(m.charts, mesh.triangles.size());
  EXPECT_EQ(m.overlapping_pairs, 0u);
  // interior edges of a 3x3 grid: 2*3*2 axis edges (length 1/3) + 9 diagonals (length sqrt(2)/3)
  EXPECT_NEAR(m.seam_length, 12.0 / 3 + 9 * std::sqrt(2.0) / 3, 1e-9);
}

TEST(MeasureAtlas, DegenerateAndZeroAreaTrianglesAreExcluded) {
  UvLayout l = single_triangle({0, 0}, {1, 0}, {0, 1});
  l = concat(l, single_triangle({0.5, 0.5}, {0.5, 0.5}, {0.6, 0.6}));  // zero UV area
  l.positions.push_back({5, 5, 5});
  l.triangles.push_back({6, 6, 6});  // zero 3D area
  for (int k = 0; k < 3; ++k) l.corner_uv.push_back({0.1 * k, 0.2 * k * k});
  const auto m = measure(l);
  EXPECT_EQ(m.triangles, 3u);
  EXPECT_EQ(m.degenerate_uv, 1u);
  EXPECT_EQ(m.zero_area_3d, 1u);
  EXPECT_NEAR(m.stretch_l2, 1.0, 1e-12);
  EXPECT_NEAR(m.sum_a3_included, 0.5, 1e-15);
}

TEST(MeasureAtlas, RejectsMalformedLayouts) {
  RunContext run;
  UvLayout l = single_triangle({0, 0}, {1, 0}, {0, 1});
  l.corner_uv.pop_back();
  EXPECT_FALSE(measure_atlas(l, {}, run).has_value());
  l = single_triangle({0, 0}, {1, 0}, {0, 1});
  l.triangles[0][2] = 7;
  EXPECT_EQ(measure_atlas(l, {}, run).error().code, Errc::invalid_argument);
}

// The page raster runs in bands of rows on whichever threads are free (metrics/page_raster.h): coverage and
// gutter are those of one pass whatever the threads, on one page and on several.
TEST(MeasureAtlas, RasterFiguresAreTheSameOnAnyNumberOfThreads) {
  // 6 x 6 squares of 0.16 with gaps of 0.005 (5.12 texels at 1024), spanning every band of rows.
  const auto cell = fixtures::grid_plane(3, 3);
  UvLayout layout;
  for (int i = 0; i < 36; ++i) {
    const Eigen::Vector2d at(0.005 + (i % 6) * 0.165, 0.005 + (i / 6) * 0.165);
    UvLayout square =
        mapped(cell, [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(at + 0.16 * xy(p)); });
    for (auto& p : square.positions) p.z() += i;  // apart in 3D: each its own chart
    layout = concat(std::move(layout), square);
  }
  UvLayout paged = layout;  // the same squares, their triangles dealt to three pages, each page in [0, 1]^2
  paged.udim = false;
  for (std::size_t t = 0; t < paged.triangles.size(); ++t)
    paged.page.push_back(static_cast<std::uint32_t>(t % 3));
  for (const UvLayout* l : {&layout, &paged}) {
    const AtlasMetrics serial = measure(*l);
    ASSERT_EQ(serial.charts, 36u);
    EXPECT_GT(serial.gutter_texels, 4.0);
    EXPECT_LT(serial.gutter_texels, 6.0);
    EXPECT_NEAR(serial.coverage * serial.pages, 36 * 0.16 * 0.16, 0.01);  // every center on one page
    for (std::size_t threads : {2u, 3u}) {
      ThreadPool pool(threads);
      RunContext run;
      run.set_executor(&pool);
      auto threaded = measure_atlas(*l, {}, run);
      ASSERT_TRUE(threaded) << threaded.error().message;
      EXPECT_EQ(threaded->covered_texels, serial.covered_texels) << threads;
      EXPECT_EQ(threaded->gutter_texels, serial.gutter_texels) << threads;
      EXPECT_EQ(threaded->pages, serial.pages) << threads;
    }
  }
}

// A thread with no figures task left waits for the chart labels (metrics/page_raster.h): it returns once the
// raster is started and rasterized, or given up, or the run stopped: each case hangs without its wake-up.
TEST(PageRaster, AWaitingHelperReturnsOnStartAbandonOrCancel) {
  using namespace std::chrono_literals;
  const UvLayout layout = mapped(fixtures::grid_plane(4, 4), xy);  // the unit square: every center covered
  const std::vector<std::uint32_t> chart(layout.triangles.size(), 0);
  for (const char* event : {"start", "abandon", "cancel"}) {
    SCOPED_TRACE(event);
    metrics_detail::PageRaster raster(layout, 256);
    RunContext run;
    std::thread helper([&] { raster.help(run, /*wait=*/true); });
    std::this_thread::sleep_for(50ms);  // longer than the wait's slice
    if (event == std::string("start")) raster.start(chart);
    if (event == std::string("abandon")) raster.abandon();
    if (event == std::string("cancel")) run.cancel();
    helper.join();
    if (event != std::string("start")) continue;
    auto figures = raster.finish(run);
    ASSERT_TRUE(figures) << figures.error().message;
    EXPECT_EQ(figures->covered, 256u * 256u);
  }
}

// Each band of rows rasterizes the rows its gutter search reads above it (metrics/page_raster.cpp): a pair of
// charts d texels apart across a band's last row is found up to the cap, and capped past it.
TEST(MeasureAtlas, GutterAcrossBandsOfRows) {
  auto rectangle = [](double x0, double x1, double y0, double y1, double z) {
    return texel_rectangle(1024, x0, x1, y0, y1, z);
  };
  // The lower chart's top edge at row + 0.5 touches texel row `row`; the upper one's bottom edge, d higher,
  // touches row + d: their closest texel centers are d apart. Rows 63 and 127 end bands, 100 is inside one.
  for (int row : {63, 100, 127}) {
    for (int d : {1, 2, 9, 15, 16, 17}) {
      const double edge = row + 0.5;
      const UvLayout layout = concat(rectangle(100.25, 300.25, 10.25, edge, 0),
                                     rectangle(150.25, 350.25, edge + d, edge + d + 90, 5));
      for (std::size_t threads : {1u, 2u}) {
        ThreadPool pool(threads);
        RunContext run;
        run.set_executor(&pool);
        auto m = measure_atlas(layout, {}, run);
        ASSERT_TRUE(m) << m.error().message;
        ASSERT_EQ(m->charts, 2u);
        if (d <= kGutterCap) {
          EXPECT_EQ(m->gutter_texels, d) << "row " << row << ", " << threads << " threads";
          EXPECT_FALSE(m->gutter_capped);
        } else {
          EXPECT_EQ(m->gutter_texels, kGutterCap) << "row " << row << ", " << threads << " threads";
          EXPECT_TRUE(m->gutter_capped);
        }
      }
    }
  }
}

// A thread reuses its band window, clearing only what the last band claimed (metrics/page_raster.cpp): a
// later band sees none of an earlier band's charts. Chart a lies in the second band (the first one's window
// is shorter, and the second one's is made anew); b and c in the fifth, where b sits in the window rows a
// used, 5 texels right of them. The charts are all more than the cap apart.
TEST(MeasureAtlas, ALaterBandSeesNoneOfAnEarlierBandsCharts) {
  auto rectangle = [](double x0, double x1, double y0, double y1, double z) {
    return texel_rectangle(1024, x0, x1, y0, y1, z);
  };
  const UvLayout layout =
      concat(concat(rectangle(10.25, 100.25, 74.25, 104.25, 0), rectangle(105.25, 200.25, 266.25, 296.25, 5)),
             rectangle(600.25, 700.25, 266.25, 296.25, 10));
  const AtlasMetrics m = measure(layout);  // one thread: every band in one window
  ASSERT_EQ(m.charts, 3u);
  EXPECT_EQ(m.gutter_texels, kGutterCap);
  EXPECT_TRUE(m.gutter_capped);
}

// Coverage and gutter at the contract's largest resolution, as uvjudge computes them there.
TEST(MeasureAtlas, RasterFiguresAtTheLargestResolution) {
  auto rectangle = [](double x0, double x1, double y0, double y1, double z) {
    return texel_rectangle(kMaxRasterResolution, x0, x1, y0, y1, z);
  };
  // Centers x + 0.5 in [1000.25, 5000.25]: 4000 columns; rows 200..3099 and 3105..6104: 2900 and 3000.
  const UvLayout layout = concat(rectangle(1000.25, 5000.25, 200.25, 3099.75, 0),
                                 rectangle(1000.25, 5000.25, 3104.75, 6104.75, 5));
  MetricsOptions options;
  options.resolution = kMaxRasterResolution;
  const AtlasMetrics m = measure(layout, options);
  ASSERT_EQ(m.charts, 2u);
  EXPECT_EQ(m.covered_texels, 4000u * (2900u + 3000u));
  EXPECT_EQ(m.gutter_texels, 5.0);  // touched rows 3099 and 3104
}

//! Adds the texel centers inside the triangle with texel-space corners `p`, by the raster's edge test
//! (metrics/page_raster.cpp) texel by texel over its box.
void add_centers_inside(std::array<Eigen::Vector2d, 3> p, int resolution,
                        std::set<std::pair<int, int>>& out) {
  const Eigen::Vector2d u = p[1] - p[0], v = p[2] - p[0];
  const double twice_area = u.x() * v.y() - u.y() * v.x();
  if (twice_area == 0) return;
  if (twice_area < 0) std::swap(p[1], p[2]);
  const Eigen::Vector2d lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]), hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
  const int x0 = std::max(0, int(std::ceil(lo.x() - 0.5))),
            x1 = std::min(resolution - 1, int(std::floor(hi.x() - 0.5)));
  const int y0 = std::max(0, int(std::ceil(lo.y() - 0.5))),
            y1 = std::min(resolution - 1, int(std::floor(hi.y() - 0.5)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      bool inside = true;
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector2d &s = p[e], &t = p[(e + 1) % 3];
        const double a = -(t.y() - s.y()), b = t.x() - s.x(), c = -(a * s.x() + b * s.y());
        inside = inside && a * (x + 0.5) + b * (y + 0.5) + c >= 0;
      }
      if (inside) out.insert({x, y});
    }
}

// The raster tests the texel centers of each row's span of a triangle, found from the edges' crossings
// widened a little against rounding (metrics/page_raster.cpp): it must count exactly the centers that the
// edge test holds for texel by texel, also for slivers, edges near the horizontal and far from the origin.
TEST(MeasureAtlas, CoveredCentersAreThoseTheEdgeTestHolds) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int resolution : {997, kMaxRasterResolution}) {
    const double r = resolution;
    UvLayout layout;
    std::set<std::pair<int, int>> expected;
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector2d a(r * (0.02 + 0.95 * unit(rng)), r * (0.02 + 0.95 * unit(rng)));
      const double length = 2 + 30 * unit(rng), turn = 2 * std::numbers::pi * unit(rng);
      Eigen::Vector2d b = a + length * Eigen::Vector2d(std::cos(turn), std::sin(turn));
      Eigen::Vector2d c = a + (2 + 30 * unit(rng)) * Eigen::Vector2d(unit(rng) - 0.5, unit(rng) - 0.5);
      if (k % 3 == 1)  // a sliver along ab
        c = a + (0.3 + unit(rng)) * (b - a) + 0.05 * unit(rng) * Eigen::Vector2d(-(b - a).y(), (b - a).x());
      if (k % 3 == 2)  // an edge just steep enough for the raster to use its crossings
        b = a + Eigen::Vector2d(length, length * 1.5e-6), c = a + Eigen::Vector2d(0.4 * length, 3.7);
      layout = concat(std::move(layout), single_triangle(a / r, b / r, c / r));
      add_centers_inside({(a / r) * r, (b / r) * r, (c / r) * r}, resolution,
                         expected);  // as the raster scales
    }
    MetricsOptions options;
    options.resolution = resolution;
    const AtlasMetrics m = measure(layout, options);
    ASSERT_GT(expected.size(), 3000u);
    EXPECT_EQ(m.covered_texels, expected.size()) << resolution;
  }
}

TEST(MeasureAtlas, CancelledRunStops) {
  RunContext run;
  run.cancel();
  const auto mesh = fixtures::grid_plane(200, 200);
  const auto m = measure_atlas(mapped(mesh, xy), {}, run);
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, Errc::cancelled);
}

TEST(OverlapSearch, AgreesWithBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0, 1), size(-0.08, 0.08);
  std::vector<metrics_detail::UvCorners> tris;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector2d c(pos(rng), pos(rng));
    tris.push_back({c, c + Eigen::Vector2d(size(rng), size(rng)), c + Eigen::Vector2d(size(rng), size(rng))});
  }
  std::uint64_t brute = 0;
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (std::size_t j = i + 1; j < tris.size(); ++j)
      brute += metrics_detail::uv_triangles_overlap(tris[i], tris[j]);
  ASSERT_GT(brute, 50u);
  const auto found = metrics_detail::find_overlapping_pairs(tris, {}, nullptr);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->pairs, brute);
  EXPECT_FALSE(found->truncated);
}

TEST(OverlapSearch, StackedLayoutIsCappedAsALowerBound) {
  // 300 copies of one triangle: 300*299/2 overlapping pairs, capped at 1000 tests.
  std::vector<metrics_detail::UvCorners> tris(
      300, {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)});
  EXPECT_EQ(metrics_detail::find_overlapping_pairs(tris, {}, nullptr)->pairs, 300u * 299 / 2);
  metrics_detail::OverlapSearchOptions capped;
  capped.max_tests = 1000;
  const auto found = metrics_detail::find_overlapping_pairs(tris, capped, nullptr);
  EXPECT_TRUE(found->truncated);
  EXPECT_EQ(found->pairs, 1000u);
}

TEST(CombineAtlases, WeightsByAreaAndNormalisesEachAtlas) {
  const auto iso = measure(single_triangle({0, 0}, {1, 0}, {0, 1}));
  const auto scaled = measure(single_triangle({0, 0}, {0.5, 0}, {0, 0.25}));  // σ ratio 2, inside
  const std::vector<AtlasMetrics> atlases{iso, scaled};
  const auto t = combine_atlases(atlases);
  EXPECT_EQ(t.triangles, 2u);
  EXPECT_EQ(t.charts, 2u);
  // equal 3D areas: L2² = (1 + 1.25) / 2; qc mean (1 + 2) / 2
  EXPECT_NEAR(t.stretch_l2, std::sqrt((1.0 + 1.25) / 2), 1e-12);
  EXPECT_NEAR(t.stretch_linf, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(t.qc_mean, 1.5, 1e-12);
  EXPECT_NEAR(t.qc_p95, 2.0, 2 * AtlasMetrics::kQcBinWidth * 2.0);
  // packing: the unweighted mean of the atlases' efficiencies
  EXPECT_NEAR(t.packing_efficiency, (0.5 + 0.0625) / 2, 1e-12);
  EXPECT_NEAR(t.uv_area, 0.5625, 1e-12);
  EXPECT_TRUE(t.chart_metrics.empty());
}

TEST(MetricsJson, HasExactlyTheContractKeys) {
  auto m = measure(single_triangle({0, 0}, {1, 0}, {0, 1}));
  const std::set<std::string> expected{"triangles",
                                       "charts",
                                       "flipped",
                                       "overlapping_pairs",
                                       "degenerate_uv",
                                       "zero_area_3d",
                                       "stretch_l2",
                                       "stretch_linf",
                                       "qc_mean",
                                       "qc_p95",
                                       "qc_max",
                                       "angle_error_mean_deg",
                                       "area_distortion",
                                       "area_fraction_outside",
                                       "uv_area",
                                       "area_3d",
                                       "packing_efficiency",
                                       "fraction_inside",
                                       "seam_length",
                                       "seam_normalized",
                                       "texels_per_unit",
                                       "texel_density_cv",
                                       "pages",
                                       "coverage",
                                       "gutter_texels",
                                       "gutter_capped",
                                       "charts_detail"};
  auto j = to_json(m);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, expected);
  ASSERT_EQ(j["charts_detail"].size(), 1u);
  EXPECT_EQ(j["charts_detail"][0].size(), 10u);
  EXPECT_EQ(j["charts_detail"][0]["triangles"], 1);
  m.chart_metrics.clear();
  m.qc_max = INFINITY;
  j = to_json(m);
  EXPECT_FALSE(j.contains("charts_detail"));
  EXPECT_TRUE(j["qc_max"].is_null());
  EXPECT_EQ(j["triangles"], 1);
}

}  // namespace
}  // namespace unfold
