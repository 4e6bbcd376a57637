// Convex hull and minimum-area rectangle against a brute-force sweep over rotations.
#include "pack/min_area_box.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace unfold {
namespace {

double hash_unit(std::uint64_t x) {  // deterministic value in [-1, 1)
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / 4503599627370496.0 - 1.0;
}

Eigen::Vector2d extent(const std::vector<Eigen::Vector2d>& pts, double angle) {
  const Eigen::Rotation2Dd r(angle);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto& p : pts) {
    const Eigen::Vector2d q = r * p;
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

TEST(ConvexHull, SquareWithInteriorAndCollinearPoints) {
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {0.5, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}, {1, 1}};
  const auto hull = convex_hull(pts);
  ASSERT_EQ(hull.size(), 4u);
  double area = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_DOUBLE_EQ(0.5 * area, 1.0);  // counter-clockwise
}

// Many points (past the size where inner points are dropped before the sort): the hull must hold every point,
// turn strictly left at every vertex and use input points only, which makes it the convex hull.
TEST(ConvexHull, ManyPointsGiveTheHullOfAll) {
  for (const int n : {65, 500, 20000}) {
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < n; ++i) {  // a disc of jittered points plus a ring of exact ones on a square
      const double a = std::numbers::pi * hash_unit(2 * i), r = std::sqrt(std::abs(hash_unit(2 * i + 1)));
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
      if (i % 50 == 0) pts.emplace_back(i % 100 == 0 ? 1.0 : -1.0, 0.02 * (i % 97) - 0.97);
    }
    const auto hull = convex_hull(pts);
    ASSERT_GE(hull.size(), 3u) << n;
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d &a = hull[i], &b = hull[(i + 1) % hull.size()], &c = hull[(i + 2) % hull.size()];
      const Eigen::Vector2d e = b - a;
      EXPECT_GT(e.x() * (c - b).y() - e.y() * (c - b).x(), 0.0) << n << " vertex " << i;
      EXPECT_NE(std::find(pts.begin(), pts.end(), a), pts.end());
      for (const auto& p : pts) ASSERT_GE(e.x() * (p - a).y() - e.y() * (p - a).x(), -1e-12) << n;
    }
  }
}

TEST(MinAreaBox, RotatedRectangleIsTurnedBack) {
  std::vector<Eigen::Vector2d> pts;
  const Eigen::Rotation2Dd r(0.4);
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 2; ++j) pts.push_back(r * Eigen::Vector2d(0.5 * i, 0.5 * j) + Eigen::Vector2d(5, -2));
  const Eigen::Vector2d e = extent(pts, min_area_rotation(pts));
  EXPECT_NEAR(e.x(), 3.0, 1e-9);
  EXPECT_NEAR(e.y(), 1.0, 1e-9);
}

TEST(MinAreaBox, TallBoxesAreLaidFlat) {
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {1, 4}, {0, 4}};
  const Eigen::Vector2d e = extent(pts, min_area_rotation(pts));
  EXPECT_NEAR(e.x(), 4.0, 1e-12);
  EXPECT_NEAR(e.y(), 1.0, 1e-12);
}

TEST(MinAreaBox, CollinearPointsLieOnTheXAxis) {
  const std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  const Eigen::Vector2d e = extent(pts, min_area_rotation(pts));
  EXPECT_NEAR(e.x(), 3 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(e.y(), 0.0, 1e-12);
}

TEST(MinAreaBox, NoRotationBeatsIt) {
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Eigen::Vector2d> pts;
    const int n = 3 + trial * 5;
    for (int i = 0; i < n; ++i)
      pts.emplace_back(2.0 * hash_unit(1000 * trial + 2 * i), 0.7 * hash_unit(1000 * trial + 2 * i + 1));
    const double angle = min_area_rotation(pts);
    const Eigen::Vector2d e = extent(pts, angle);
    EXPECT_GE(e.x(), e.y() - 1e-12);
    const double area = e.prod();
    for (int k = 0; k < 3600; ++k) {
      const double brute = extent(pts, k * std::numbers::pi / 3600).prod();
      ASSERT_LE(area, brute * (1 + 1e-9)) << "trial " << trial << " angle step " << k;
    }
  }
}

}  // namespace
}  // namespace unfold
