// Fixed texel density (PackOptions::texels_per_unit): checked on the placed UVs with an independent exact
// rasterizer, page by page: charts' touched texels stay more than `padding` texels apart, the border keeps
// `padding` empty texels, every chart has the requested density (unless reported as scaled down), charts
// spill onto further pages in order, a chart larger than a page is scaled down and reported, never cut, and
// the result is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "pack/pack.h"

namespace unfold {
namespace {

void add_rect(PackChart& c, Eigen::Vector2d lo, Eigen::Vector2d hi) {
  const auto base = static_cast<std::uint32_t>(c.points.size());
  c.points.insert(c.points.end(), {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}});
  c.triangles.push_back({base, base + 1, base + 2});
  c.triangles.push_back({base, base + 2, base + 3});
}

//! Squares, strips, L shapes and discs of assorted sizes (chart units), turned and offset.
std::vector<PackChart> shaped_charts(int count, double size) {
  std::vector<PackChart> charts(count);
  for (int i = 0; i < count; ++i) {
    PackChart& c = charts[i];
    const double s = size * (0.5 + (i * 37 % 11) / 10.0);
    switch (i % 4) {
      case 0: add_rect(c, {0, 0}, {4 * s, 0.4 * s}); break;
      case 1:
        add_rect(c, {0, 0}, {2 * s, 0.6 * s});
        add_rect(c, {0, 0.6 * s}, {0.6 * s, 2 * s});
        break;
      case 2: add_rect(c, {0, 0}, {s, s}); break;
      default:
        c.points.push_back({0, 0});
        for (int k = 0; k < 16; ++k) {
          const double a = 2 * std::numbers::pi * k / 16;
          c.points.push_back({s * std::cos(a), s * std::sin(a)});
          c.triangles.push_back({0, 1 + static_cast<std::uint32_t>(k), 1 + static_cast<std::uint32_t>((k + 1) % 16)});
        }
    }
    const double a = 0.7 * i, cs = std::cos(a), sn = std::sin(a);
    for (auto& p : c.points) p = Eigen::Vector2d(cs * p.x() - sn * p.y() + 13 * i, sn * p.x() + cs * p.y() - 5 * i);
  }
  return charts;
}

double area(const PackChart& c, const std::vector<Eigen::Vector2d>& pts) {
  double a = 0;
  for (const auto& t : c.triangles) {
    const Eigen::Vector2d u = pts[t[1]] - pts[t[0]], v = pts[t[2]] - pts[t[0]];
    a += 0.5 * std::abs(u.x() * v.y() - u.y() * v.x());
  }
  return a;
}

std::vector<Eigen::Vector2d> placed(const PackChart& c, const PackResult& r, std::size_t i) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : c.points) out.push_back(r.placements[i].apply(p, r.scale));
  return out;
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

//! Clashes (two charts' texels within `padding` Chebyshev, or sharing one) and border texels on one page;
//! `outside` when a chart reaches past the page.
void count_page(const std::vector<PackChart>& charts, const PackResult& r, std::uint32_t page, int res, int padding,
                int& clashes, int& border, bool& outside) {
  std::vector<int> own(static_cast<std::size_t>(res) * res, -1);
  for (std::size_t c = 0; c < charts.size(); ++c) {
    if (r.page[c] != page) continue;
    const auto pts = placed(charts[c], r, c);
    std::set<std::pair<int, int>> mine;
    for (const auto& t : charts[c].triangles) {
      Eigen::Vector2d v[3];
      for (int k = 0; k < 3; ++k) v[k] = pts[t[k]].cast<float>().cast<double>() * res;
      const int x0 = int(std::floor(std::min({v[0].x(), v[1].x(), v[2].x()}))) - 1;
      const int x1 = int(std::floor(std::max({v[0].x(), v[1].x(), v[2].x()}))) + 1;
      const int y0 = int(std::floor(std::min({v[0].y(), v[1].y(), v[2].y()}))) - 1;
      const int y1 = int(std::floor(std::max({v[0].y(), v[1].y(), v[2].y()}))) + 1;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          if (texel_touches(v, x, y)) {
            if (x < 0 || y < 0 || x >= res || y >= res) outside = true;
            else mine.emplace(x, y);
          }
    }
    for (auto [x, y] : mine) {
      int& o = own[static_cast<std::size_t>(y) * res + x];
      if (o != -1) ++clashes;
      o = int(c);
    }
  }
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) {
      const int o = own[static_cast<std::size_t>(y) * res + x];
      if (o < 0) continue;
      if (x < padding || y < padding || x >= res - padding || y >= res - padding) ++border;
      for (int dy = -padding; dy <= padding; ++dy)
        for (int dx = -padding; dx <= padding; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= res || v >= res) continue;
          const int q = own[static_cast<std::size_t>(v) * res + u];
          if (q >= 0 && q != o) ++clashes;
        }
    }
}

PackResult run_pack(const std::vector<PackChart>& charts, const PackOptions& o) {
  RunContext run;
  auto r = pack(charts, o, run);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
  return r ? *r : PackResult{};
}

PackOptions density_options(double texels_per_unit) {
  PackOptions o;
  o.resolution = 256, o.padding = 2, o.texels_per_unit = texels_per_unit;
  return o;
}

TEST(PagePack, SpillsOntoPagesWithPaddingBorderAndOneDensity) {
  const auto charts = shaped_charts(60, 1.0);
  const PackOptions o = density_options(30.0);
  const PackResult r = run_pack(charts, o);
  ASSERT_EQ(r.page.size(), charts.size());
  double texels = 0;
  for (const auto& c : charts) texels += area(c, c.points) * o.texels_per_unit * o.texels_per_unit;
  std::printf("  %zu charts, %.0f texels of chart area, %u pages\n", charts.size(), texels, r.pages);
  ASSERT_GT(texels, 1.2 * o.resolution * o.resolution);  // the fixture needs more than one page
  EXPECT_GE(r.pages, 2u);
  EXPECT_EQ(r.scaled_down, 0u);
  std::set<std::uint32_t> used(r.page.begin(), r.page.end());
  EXPECT_EQ(used.size(), r.pages);  // pages 0..pages-1, none empty
  EXPECT_EQ(*used.rbegin() + 1, r.pages);
  for (std::size_t c = 0; c < charts.size(); ++c) {  // density recomputed from the placed UVs
    const double d = o.resolution * std::sqrt(area(charts[c], placed(charts[c], r, c)) / area(charts[c], charts[c].points));
    EXPECT_NEAR(d, o.texels_per_unit, 1e-9 * o.texels_per_unit) << "chart " << c;
  }
  for (std::uint32_t p = 0; p < r.pages; ++p) {
    int clashes = 0, border = 0;
    bool outside = false;
    count_page(charts, r, p, o.resolution, o.padding, clashes, border, outside);
    EXPECT_EQ(clashes, 0) << "page " << p;
    EXPECT_EQ(border, 0) << "page " << p;
    EXPECT_FALSE(outside) << "page " << p;
  }
}

TEST(PagePack, FitsOnePageWhenTheDensityAllows) {
  const auto charts = shaped_charts(12, 1.0);
  const PackResult r = run_pack(charts, density_options(4.0));
  EXPECT_EQ(r.pages, 1u);
  for (auto p : r.page) EXPECT_EQ(p, 0u);
}

TEST(PagePack, ChartLargerThanAPageIsScaledDownAndReportedNotCut) {
  auto charts = shaped_charts(8, 1.0);
  PackChart big;
  add_rect(big, {0, 0}, {40, 25});  // 480 x 300 texels at 12 texels per unit: larger than a 256 page
  charts.push_back(big);
  const PackOptions o = density_options(12.0);
  const PackResult r = run_pack(charts, o);
  EXPECT_EQ(r.scaled_down, 1u);
  const std::size_t b = charts.size() - 1;
  EXPECT_LT(r.placements[b].shrink, 1.0);
  for (std::size_t c = 0; c < b; ++c) EXPECT_EQ(r.placements[c].shrink, 1.0);
  for (std::uint32_t p = 0; p < r.pages; ++p) {
    int clashes = 0, border = 0;
    bool outside = false;
    count_page(charts, r, p, o.resolution, o.padding, clashes, border, outside);
    EXPECT_EQ(clashes, 0);
    EXPECT_EQ(border, 0);
    EXPECT_FALSE(outside) << "the big chart must be whole inside its page";
  }
  // whole: its UV area is its own area at the shrunk density
  const double s = r.scale * r.placements[b].shrink;
  EXPECT_NEAR(area(big, placed(big, r, b)), s * s * area(big, big.points), 1e-12);
}

TEST(PagePack, Deterministic) {
  const auto charts = shaped_charts(40, 1.0);
  const PackResult a = run_pack(charts, density_options(30.0)), b = run_pack(charts, density_options(30.0));
  EXPECT_GE(a.pages, 2u);
  ASSERT_EQ(a.placements.size(), b.placements.size());
  EXPECT_EQ(a.page, b.page);
  for (std::size_t c = 0; c < a.placements.size(); ++c) {
    EXPECT_EQ(a.placements[c].translation, b.placements[c].translation);
    EXPECT_EQ(a.placements[c].rotation, b.placements[c].rotation);
  }
}

TEST(PagePack, RejectsNegativeDensity) {
  RunContext run;
  auto r = pack(shaped_charts(3, 1.0), density_options(-1.0), run);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
}

}  // namespace
}  // namespace unfold
