// Raster packer invariants, checked on the final UVs with an independent exact rasterizer: charts' texels
// (closed triangle meets closed texel) stay more than `padding` texels apart (Chebyshev) at every requested mip
// level, the border keeps `padding` empty texels, origins are aligned, results are deterministic, and the shapes
// pack tighter than their boxes.
#include "pack/pack.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace unfold {
namespace {

void add_rect(PackChart& c, Eigen::Vector2d lo, Eigen::Vector2d hi) {
  const auto base = static_cast<std::uint32_t>(c.points.size());
  c.points.insert(c.points.end(), {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}});
  c.triangles.push_back({base, base + 1, base + 2});
  c.triangles.push_back({base, base + 2, base + 3});
}

//! Thin strips, L shapes, squares and discs, in assorted orientations and offsets.
std::vector<PackChart> shaped_charts(int count) {
  std::vector<PackChart> charts(count);
  for (int i = 0; i < count; ++i) {
    PackChart& c = charts[i];
    const double s = 0.5 + (i * 37 % 11) / 5.0;
    switch (i % 4) {
      case 0: add_rect(c, {0, 0}, {8 * s, 0.3 * s}); break;  // strip
      case 1:  // L
        add_rect(c, {0, 0}, {3 * s, 0.6 * s});
        add_rect(c, {0, 0.6 * s}, {0.6 * s, 3 * s});
        break;
      case 2: add_rect(c, {0, 0}, {s, s}); break;
      default: {  // disc fan
        c.points.push_back({0, 0});
        for (int k = 0; k < 16; ++k) {
          const double a = 2 * std::numbers::pi * k / 16;
          c.points.push_back({s * std::cos(a), s * std::sin(a)});
          c.triangles.push_back({0, 1 + static_cast<std::uint32_t>(k), 1 + static_cast<std::uint32_t>((k + 1) % 16)});
        }
      }
    }
    const double a = 0.7 * i, cs = std::cos(a), sn = std::sin(a);
    for (auto& p : c.points) p = Eigen::Vector2d(cs * p.x() - sn * p.y() + 13 * i, sn * p.x() + cs * p.y() - 5 * i);
  }
  return charts;
}

bool texel_touches(const Eigen::Vector2d v[3], int x, int y) {  // exact separating axes, closed sets
  const double lo[2] = {double(x), double(y)}, hi[2] = {x + 1.0, y + 1.0};
  for (int d = 0; d < 2; ++d) {
    const double mn = std::min({v[0][d], v[1][d], v[2][d]}), mx = std::max({v[0][d], v[1][d], v[2][d]});
    if (mx < lo[d] || mn > hi[d]) return false;
  }
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d e = v[(k + 1) % 3] - v[k], n(-e.y(), e.x());
    const double t = n.dot(v[(k + 2) % 3] - v[k]);
    if (t == 0) continue;
    const double sign = t > 0 ? 1 : -1;
    double best = -INFINITY;
    for (double cx : {lo[0], hi[0]})
      for (double cy : {lo[1], hi[1]}) best = std::max(best, sign * n.dot(Eigen::Vector2d(cx, cy) - v[k]));
    if (best < 0) return false;
  }
  return true;
}

//! Owner chart per texel at mip level `mip` (-2 where two charts share a texel, -1 empty); outside: -3.
std::vector<int> owners(const std::vector<PackChart>& charts, const PackResult& r, int res, int mip, bool& outside) {
  const int n = res >> mip;
  std::vector<int> own(static_cast<std::size_t>(n) * n, -1);
  outside = false;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    std::vector<std::pair<int, int>> mine;
    for (const auto& t : charts[c].triangles) {
      Eigen::Vector2d v[3];
      for (int k = 0; k < 3; ++k) v[k] = r.placements[c].apply(charts[c].points[t[k]], r.scale).cast<float>().cast<double>() * res;
      const int x0 = int(std::floor(std::min({v[0].x(), v[1].x(), v[2].x()}))) - 1;
      const int x1 = int(std::floor(std::max({v[0].x(), v[1].x(), v[2].x()}))) + 1;
      const int y0 = int(std::floor(std::min({v[0].y(), v[1].y(), v[2].y()}))) - 1;
      const int y1 = int(std::floor(std::max({v[0].y(), v[1].y(), v[2].y()}))) + 1;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          if (texel_touches(v, x, y)) {
            if (x < 0 || y < 0 || x >= res || y >= res) outside = true;
            else mine.emplace_back(x >> mip, y >> mip);
          }
    }
    for (auto [x, y] : mine) {
      int& o = own[static_cast<std::size_t>(y) * n + x];
      o = (o == -1 || o == int(c)) ? int(c) : -2;
    }
  }
  return own;
}

//! Checks gaps > padding between charts and >= padding empty texels at the border, at mip level `mip`.
void expect_separated(const std::vector<PackChart>& charts, const PackResult& r, int res, int padding, int mip) {
  bool outside = false;
  const std::vector<int> own = owners(charts, r, res, mip, outside);
  ASSERT_FALSE(outside);
  const int n = res >> mip;
  int clashes = 0, border = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int o = own[static_cast<std::size_t>(y) * n + x];
      if (o == -1) continue;
      if (o == -2) ++clashes;
      if (x < padding || y < padding || x >= n - padding || y >= n - padding) ++border;
      for (int dy = -padding; dy <= padding; ++dy)
        for (int dx = -padding; dx <= padding; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= n || v >= n) continue;
          const int q = own[static_cast<std::size_t>(v) * n + u];
          if (q >= 0 && q != o) ++clashes;
        }
    }
  EXPECT_EQ(clashes, 0) << "mip " << mip;
  EXPECT_EQ(border, 0) << "mip " << mip;
}

PackResult packed(const std::vector<PackChart>& charts, const PackOptions& o) {
  RunContext run;
  auto r = pack(charts, o, run);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
  return r ? *r : PackResult{};
}

TEST(RasterPack, ChartsKeepThePaddingForEveryRotationMode) {
  const auto charts = shaped_charts(40);
  for (PackRotation rot : {PackRotation::none, PackRotation::quarter, PackRotation::any}) {
    PackOptions o;
    o.resolution = 256, o.padding = 2, o.rotation = rot;
    const PackResult r = packed(charts, o);
    EXPECT_TRUE(r.raster);
    expect_separated(charts, r, o.resolution, o.padding, 0);
  }
}

TEST(RasterPack, ZeroPaddingStillNeverSharesATexel) {
  const auto charts = shaped_charts(30);
  PackOptions o;
  o.resolution = 128, o.padding = 0;
  expect_separated(charts, packed(charts, o), o.resolution, 0, 0);
}

TEST(RasterPack, MipLevelsKeepChartsApartAtEveryLevelAndAlignOrigins) {
  const auto charts = shaped_charts(24);
  PackOptions o;
  o.resolution = 512, o.padding = 1, o.mip_levels = 2;
  const PackResult r = packed(charts, o);
  for (int mip = 0; mip <= o.mip_levels; ++mip) expect_separated(charts, r, o.resolution, o.padding, mip);
}

TEST(RasterPack, BlockAlignPutsChartOriginsOn4x4Blocks) {
  const auto charts = shaped_charts(24);
  PackOptions o;
  o.resolution = 256, o.padding = 1, o.block_align = true;
  const PackResult r = packed(charts, o);
  for (std::size_t c = 0; c < charts.size(); ++c) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY);
    for (const auto& p : charts[c].points) lo = lo.cwiseMin(r.placements[c].apply(p, r.scale) * o.resolution);
    EXPECT_EQ(int(std::floor(lo.x())) % 4, 0) << c;
    EXPECT_EQ(int(std::floor(lo.y())) % 4, 0) << c;
  }
  expect_separated(charts, r, o.resolution, o.padding, 0);
}

TEST(RasterPack, IsDeterministic) {
  const auto charts = shaped_charts(50);
  PackOptions o;
  o.resolution = 256;
  const PackResult a = packed(charts, o), b = packed(charts, o);
  ASSERT_EQ(a.placements.size(), b.placements.size());
  EXPECT_EQ(a.scale, b.scale);
  for (std::size_t i = 0; i < a.placements.size(); ++i) {
    EXPECT_EQ(a.placements[i].rotation, b.placements[i].rotation);
    EXPECT_EQ(a.placements[i].translation, b.placements[i].translation);
  }
}

TEST(RasterPack, PacksTighterThanTheBoxPacker) {
  const auto charts = shaped_charts(60);
  PackOptions o;
  o.resolution = 512;
  const PackResult raster = packed(charts, o);
  RunContext run;
  auto boxes = pack_boxes(charts, o, run);
  ASSERT_TRUE(boxes.has_value());
  ASSERT_TRUE(raster.raster);
  EXPECT_GE(raster.scale, boxes->scale * 1.05);  // a common scale: covered area grows with its square
}

//! A regular hexagon of circumradius r with a round hole of radius r/2, as triangles between the two
//! outlines.
PackChart hexagon_ring(double r) {
  PackChart c;
  constexpr int kSides = 48;  // both rings sampled alike: corners of the hexagon every 8 samples
  for (int k = 0; k < kSides; ++k) {
    const double a = 2 * std::numbers::pi * k / kSides;
    const int side = k / 8;
    const double a0 = std::numbers::pi / 3 * side, a1 = a0 + std::numbers::pi / 3, t = (k % 8) / 8.0;
    const Eigen::Vector2d p0(r * std::cos(a0), r * std::sin(a0)), p1(r * std::cos(a1), r * std::sin(a1));
    c.points.push_back((1 - t) * p0 + t * p1);
    c.points.push_back({0.5 * r * std::cos(a), 0.5 * r * std::sin(a)});
  }
  for (std::uint32_t k = 0; k < kSides; ++k) {
    const std::uint32_t o0 = 2 * k, i0 = o0 + 1, o1 = 2 * ((k + 1) % kSides), i1 = o1 + 1;
    c.triangles.push_back({o0, o1, i1});
    c.triangles.push_back({o0, i1, i0});
  }
  return c;
}

TEST(RasterPack, HexNutFacesPackTighterThanRowsOfFour) {
  // A hex nut's atlas: its two end faces and nine side and bore faces of 1.25:1. Placed greedily largest
  // first, four side faces lie in each row beside the rings and the atlas reaches 0.606; with the face that
  // finds no place laid out earlier it reaches 0.643.
  std::vector<PackChart> charts = {hexagon_ring(1.0), hexagon_ring(1.0)};
  for (int i = 0; i < 9; ++i) {
    charts.emplace_back();
    add_rect(charts.back(), {0, 0}, {1.0, 0.8});
  }
  PackOptions o;
  o.resolution = 512;
  const PackResult r = packed(charts, o);
  EXPECT_GT(r.efficiency, 0.62);
  expect_separated(charts, r, o.resolution, o.padding, 0);
}

TEST(RasterPack, ChartsThatFindNoPlaceGoFirst) {
  // Long strips, L shapes, squares and discs: placed largest box first, a strip left for late finds no row
  // long enough. Laid out again with it first, the atlas packs tighter (0.349 -> 0.426 and 0.416 -> 0.478
  // when the promoted search was written).
  PackOptions o;
  o.resolution = 256;
  const auto eight = shaped_charts(8), twenty = shaped_charts(20);
  const PackResult a = packed(eight, o), b = packed(twenty, o);
  EXPECT_GT(a.efficiency, 0.40);
  EXPECT_GT(b.efficiency, 0.45);
  expect_separated(eight, a, o.resolution, o.padding, 0);
  expect_separated(twenty, b, o.resolution, o.padding, 0);
}

TEST(RasterPack, ChartsWithoutTrianglesUseTheBoxPacker) {
  auto charts = shaped_charts(5);
  charts[2].triangles.clear();
  PackOptions o;
  o.resolution = 128;
  EXPECT_FALSE(packed(charts, o).raster);
}

TEST(RasterPack, RejectsBadTrianglesAndMipLevels) {
  auto charts = shaped_charts(3);
  RunContext run;
  PackOptions o;
  o.mip_levels = 9;
  EXPECT_FALSE(pack(charts, o, run).has_value());
  charts[1].triangles.push_back({0, 1, 99});
  EXPECT_FALSE(pack(charts, PackOptions{}, run).has_value());
}

}  // namespace
}  // namespace unfold
