// Packing invariants: everything inside the unit square with the border margin, boxes separated by the gutter,
// deterministic, and a scale close to the largest that fits.
#include "pack/pack.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace unfold {
namespace {

double hash01(std::uint64_t x) {  // deterministic value in [0, 1)
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / 9007199254740992.0;
}

//! Charts of assorted shapes and sizes (rotated rectangles, triangles, fans), in arbitrary positions.
std::vector<PackChart> assorted_charts(int count) {
  std::vector<PackChart> charts(count);
  for (int c = 0; c < count; ++c) {
    const double w = 0.2 + 3.0 * hash01(10 * c), h = 0.1 + 1.5 * hash01(10 * c + 1);
    const Eigen::Rotation2Dd r(6.28 * hash01(10 * c + 2));
    const Eigen::Vector2d offset(100 * hash01(10 * c + 3) - 50, 100 * hash01(10 * c + 4) - 50);
    const int kind = c % 3;
    auto& pts = charts[c].points;
    if (kind == 0) {
      for (const auto& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, h), Eigen::Vector2d(0, h),
                            Eigen::Vector2d(w / 2, h / 2)})
        pts.push_back(r * p + offset);
    } else if (kind == 1) {
      for (const auto& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(0.3 * w, h)})
        pts.push_back(r * p + offset);
    } else {
      for (int k = 0; k < 12; ++k) {
        const double a = 6.28 * k / 12, rr = 0.5 + 0.5 * hash01(100 * c + k);
        pts.push_back(r * Eigen::Vector2d(w * rr * std::cos(a), h * rr * std::sin(a)) + offset);
      }
    }
  }
  return charts;
}

struct Box {
  Eigen::Vector2d lo, hi;
};

std::vector<Box> placed_boxes(const std::vector<PackChart>& charts, const PackResult& r) {
  std::vector<Box> boxes;
  for (std::size_t i = 0; i < charts.size(); ++i) {
    Box b{Eigen::Vector2d::Constant(INFINITY), Eigen::Vector2d::Constant(-INFINITY)};
    for (const auto& p : charts[i].points) {
      const Eigen::Vector2d q = r.placements[i].apply(p, r.scale);
      b.lo = b.lo.cwiseMin(q), b.hi = b.hi.cwiseMax(q);
    }
    boxes.push_back(b);
  }
  return boxes;
}

Result<PackResult> run_pack(const std::vector<PackChart>& charts, PackOptions options) {
  RunContext run;
  return pack(charts, options, run);
}

void expect_valid_layout(const std::vector<PackChart>& charts, const PackOptions& options, const PackResult& r) {
  ASSERT_EQ(r.placements.size(), charts.size());
  ASSERT_GT(r.scale, 0.0);
  const double gap = (options.padding + 1.0) / options.resolution;
  const double tol = 1e-12;
  const auto boxes = placed_boxes(charts, r);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_GE(boxes[i].lo.minCoeff(), gap - tol) << "chart " << i;
    EXPECT_LE(boxes[i].hi.maxCoeff(), 1.0 - gap + tol) << "chart " << i;
  }
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      const double dx = std::max(boxes[j].lo.x() - boxes[i].hi.x(), boxes[i].lo.x() - boxes[j].hi.x());
      const double dy = std::max(boxes[j].lo.y() - boxes[i].hi.y(), boxes[i].lo.y() - boxes[j].hi.y());
      ASSERT_GE(std::max(dx, dy), gap - tol) << "charts " << i << " and " << j;
    }
}

TEST(Pack, AssortedChartsFitWithGutters) {
  const auto charts = assorted_charts(300);
  const PackOptions options{.resolution = 1024, .padding = 2};
  auto r = run_pack(charts, options);
  ASSERT_TRUE(r) << r.error().message;
  expect_valid_layout(charts, options, *r);
  EXPECT_GT(r->efficiency, 0.55);  // box area actually used: a skyline packer does far better than this
  EXPECT_LE(r->efficiency, 1.0);
}

TEST(Pack, IsDeterministic) {
  const auto charts = assorted_charts(120);
  auto a = run_pack(charts, {}), b = run_pack(charts, {});
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->scale, b->scale);
  for (std::size_t i = 0; i < charts.size(); ++i) {
    EXPECT_EQ(a->placements[i].rotation, b->placements[i].rotation);
    EXPECT_EQ(a->placements[i].translation, b->placements[i].translation);
  }
}

TEST(Pack, SingleSquareFillsTheAtlasBetweenBorders) {
  const std::vector<PackChart> charts{{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}}};
  const PackOptions options{.resolution = 512, .padding = 4};
  auto r = run_pack(charts, options);
  ASSERT_TRUE(r);
  expect_valid_layout(charts, options, *r);
  const double side = 1.0 - 2.0 * (options.padding + 1.0) / options.resolution;
  EXPECT_NEAR(2.0 * r->scale, side, 1e-3 * side);
  EXPECT_NEAR(r->efficiency, side * side, 2e-3);
}

TEST(Pack, GridOfEqualSquaresReachesTheOptimalScale) {
  std::vector<PackChart> charts;
  for (int i = 0; i < 16; ++i) charts.push_back({{{0, 0}, {1, 0}, {1, 1}, {0, 1}}});
  const PackOptions options{.resolution = 256, .padding = 2};
  auto r = run_pack(charts, options);
  ASSERT_TRUE(r);
  expect_valid_layout(charts, options, *r);
  const double gap = 3.0 / 256;
  const double optimal = (1.0 - gap - 4 * gap) / 4;  // 4 columns of (side + gap) in a bin of 1 - gap
  EXPECT_LE(r->scale, optimal * (1 + 1e-9));
  EXPECT_GE(r->scale, optimal * (1 - 1e-3));
}

TEST(Pack, RotatesChartsToTheirMinimumAreaBox) {
  const Eigen::Rotation2Dd turn(0.7);
  std::vector<PackChart> charts(1);
  for (const auto& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0), Eigen::Vector2d(4, 1), Eigen::Vector2d(0, 1)})
    charts[0].points.push_back(turn * p);
  auto r = run_pack(charts, {});
  ASSERT_TRUE(r);
  const auto box = placed_boxes(charts, *r)[0];
  const Eigen::Vector2d size = box.hi - box.lo;
  EXPECT_NEAR(size.x() / size.y(), 4.0, 1e-9);
}

TEST(Pack, DegenerateChartsArePlaced) {
  const std::vector<PackChart> charts{{}, {{{3, 3}}}, {{{0, 0}, {1, 1}}}, {{{0, 0}, {1, 0}, {1, 1}}}};
  const PackOptions options{.resolution = 128, .padding = 1};
  auto r = run_pack(charts, options);
  ASSERT_TRUE(r) << r.error().message;
  expect_valid_layout({charts.begin() + 1, charts.end()}, options,
                      PackResult{{r->placements.begin() + 1, r->placements.end()}, r->scale, r->efficiency});
}

TEST(Pack, TooManyChartsIsUnprocessable) {
  // At resolution 64 with padding 2 a chart needs at least 3 x 3 texels: 20 x 20 of them fit, 401 do not.
  const PackOptions options{.resolution = 64, .padding = 2};
  std::vector<PackChart> charts(400, PackChart{{{0, 0}, {1e-3, 1e-3}}});
  auto fits = run_pack(charts, options);
  ASSERT_TRUE(fits) << fits.error().message;
  expect_valid_layout(charts, options, *fits);
  charts.push_back(charts.back());
  auto r = run_pack(charts, options);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::unprocessable);
  EXPECT_NE(r.error().message.find("401"), std::string::npos);
}

TEST(Pack, RejectsBadOptionsAndPoints) {
  const auto charts = assorted_charts(3);
  auto r = run_pack(charts, {.resolution = 5, .padding = 2});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  auto bad = charts;
  bad[1].points[0].x() = NAN;
  r = run_pack(bad, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
}

TEST(Pack, EmptyInputGivesAnEmptyResult) {
  auto r = run_pack({}, {});
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->placements.empty());
}

TEST(Pack, HonoursCancellation) {
  RunContext run;
  run.cancel();
  auto r = pack(assorted_charts(10), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
}

TEST(Pack, ManySmallChartsStayValid) {
  const auto charts = assorted_charts(3000);
  const PackOptions options{.resolution = 4096, .padding = 2};
  auto r = run_pack(charts, options);
  ASSERT_TRUE(r);
  expect_valid_layout(charts, options, *r);
  EXPECT_GT(r->efficiency, 0.5);
}

TEST(Pack, MixedScalesStayValid) {
  // One chart far larger than the rest, a long sliver, and many small ones.
  auto charts = assorted_charts(500);
  charts.push_back({{{0, 0}, {40, 0}, {40, 30}, {0, 30}}});
  charts.push_back({{{0, 0}, {60, 0.5}, {60, 1}}});
  const PackOptions options{.resolution = 2048, .padding = 3};
  auto r = run_pack(charts, options);
  ASSERT_TRUE(r) << r.error().message;
  expect_valid_layout(charts, options, *r);
}

}  // namespace
}  // namespace unfold
