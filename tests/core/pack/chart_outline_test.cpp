// The outline rasterizer against the triangle rasterizer: never a texel less, extra texels only next to the
// boundary, and charts whose triangles turn both ways are refused (they go triangle by triangle).
#include "pack/chart_outline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace unfold {
namespace {

struct Shape {
  std::vector<Eigen::Vector2d> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

//! An n x n grid over a curved, jittered annulus sector: interior vertices, a concave boundary.
Shape curved_patch(int n) {
  Shape s;
  std::uint64_t state = 12345;
  auto jitter = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return ((state >> 33) % 1000) / 1000.0 - 0.5;
  };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      // jitter up to a fifth of the spacing: no triangle flips
      const double r = 1.0 + 2.0 * (j + (j > 0 && j < n ? 0.4 * jitter() : 0.0)) / n;
      const double a = 1.5 * std::numbers::pi * (i + (i > 0 && i < n ? 0.4 * jitter() : 0.0)) / n;
      s.points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      s.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return s;
}

//! Texels set in `a` but not in `b`, and texels set in both bitmaps of equal size.
int missing(const Bitmap& a, const Bitmap& b) {
  int n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) n += a.get(x, y) && !b.get(x, y);
  return n;
}

int count(const Bitmap& a) {
  int n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) n += a.get(x, y);
  return n;
}

TEST(ChartOutline, KeepsOnlyTheBoundaryOfAGrid) {
  const Shape s = curved_patch(10);
  const ChartOutline outline = outline_of(s.points, s.triangles);
  ASSERT_TRUE(outline.usable);
  EXPECT_EQ(outline.edges.size(), 40u);   // 4 sides of 10 edges
  EXPECT_EQ(outline.points.size(), 40u);  // one loop
}

TEST(ChartOutline, MaskHoldsEveryTriangleTexelAndLittleMore) {
  const Shape s = curved_patch(40);
  const ChartOutline outline = outline_of(s.points, s.triangles);
  ASSERT_TRUE(outline.usable);
  for (double rotation : {0.0, 0.3, 1.9})
    for (double scale : {3.0, 17.0, 60.0}) {
      const ChartMask full = rasterize_chart(s.points, s.triangles, rotation, scale, 1 << 20);
      const ChartMask fast = rasterize_outline(outline, rotation, scale, 1 << 20);
      ASSERT_EQ(full.bits.width(), fast.bits.width());
      ASSERT_EQ(full.bits.height(), fast.bits.height());
      EXPECT_EQ((full.shift - fast.shift).norm(), 0.0);
      EXPECT_EQ(missing(full.bits, fast.bits), 0) << "rotation " << rotation << " scale " << scale;
      // Extra texels can only come from the slack around boundary segments: a small share of the mask.
      EXPECT_LE(missing(fast.bits, full.bits), 0.02 * count(full.bits) + 4);
    }
}

// The packer places a layout's first chart by mask_size alone: it must be the size of the rasterized mask,
// with both rasterizers, at any turn and scale, and {0, 0} exactly where the rasterizers give no mask (a
// side's limit at the mask's longer side keeps it, one below drops it).
TEST(ChartOutline, MaskSizeIsTheRasterizedMasksSize) {
  const Shape s = curved_patch(30);
  const ChartOutline outline = outline_of(s.points, s.triangles);
  ASSERT_TRUE(outline.usable);
  for (int k = 0; k < 20; ++k) {
    const double rotation = 0.314 * k, scale = 2.0 + 7.3 * k;
    const ChartMask unbounded = rasterize_chart(s.points, s.triangles, rotation, scale, 1 << 20);
    const int longer = std::max(unbounded.bits.width(), unbounded.bits.height());
    for (int max_side : {1 << 20, longer, longer - 1}) {
      const ChartMask full = rasterize_chart(s.points, s.triangles, rotation, scale, max_side);
      const ChartMask fast = rasterize_outline(outline, rotation, scale, max_side);
      const auto full_size = mask_size(s.points, rotation, scale, max_side);
      const auto fast_size = mask_size(outline.points, rotation, scale, max_side);
      EXPECT_EQ(full.bits.width() == 0, max_side == longer - 1) << k;
      EXPECT_EQ(full_size[0], full.bits.width()) << k << " " << max_side;
      EXPECT_EQ(full_size[1], full.bits.height()) << k << " " << max_side;
      EXPECT_EQ(fast_size[0], fast.bits.width()) << k << " " << max_side;
      EXPECT_EQ(fast_size[1], fast.bits.height()) << k << " " << max_side;
    }
  }
}

// The packer rules turns out by their chords before rasterizing them: every chord texel must be in the mask
// (or a turn that fits could be skipped), and about half their rows' longest runs or more (or they rule out
// little).
TEST(ChartOutline, ChordsLieInTheMask) {
  const Shape s = curved_patch(40);
  const ChartOutline outline = outline_of(s.points, s.triangles);
  ASSERT_TRUE(outline.usable);
  for (double rotation : {0.0, 0.3, 1.9, 4.4})
    for (double scale : {3.0, 17.0, 60.0}) {
      const ChartMask mask = rasterize_outline(outline, rotation, scale, 1 << 20);
      const MaskChords found = mask_chords(outline, rotation, scale, 1 << 20, 7);
      ASSERT_EQ(found.width, mask.bits.width());
      ASSERT_EQ(found.height, mask.bits.height());
      ASSERT_FALSE(found.chords.empty());
      for (const MaskChord& chord : found.chords) {
        int longest = 0;  // the row's longest run of set texels
        for (int x = 0, run = 0; x < mask.bits.width(); ++x)
          longest = std::max(longest, run = mask.bits.get(x, chord.row) ? run + 1 : 0);
        for (int x = chord.a; x <= chord.b; ++x)
          ASSERT_TRUE(mask.bits.get(x, chord.row)) << "rotation " << rotation << " scale " << scale;
        EXPECT_GE(2 * chord.length() + 4, longest) << "rotation " << rotation << " scale " << scale;
      }
    }
}

TEST(ChartOutline, ClockwiseChartsWorkToo) {
  Shape s = curved_patch(12);
  for (auto& t : s.triangles) std::swap(t[1], t[2]);
  const ChartOutline outline = outline_of(s.points, s.triangles);
  ASSERT_TRUE(outline.usable);
  const ChartMask full = rasterize_chart(s.points, s.triangles, 0.4, 25.0, 1 << 20);
  const ChartMask fast = rasterize_outline(outline, 0.4, 25.0, 1 << 20);
  EXPECT_EQ(missing(full.bits, fast.bits), 0);
}

TEST(ChartOutline, HolesStayEmpty) {
  // A square ring of 8 quads around an empty centre.
  Shape s;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) s.points.emplace_back(i, j);
  auto at = [](int i, int j) { return static_cast<std::uint32_t>(j * 4 + i); };
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      if (i == 1 && j == 1) continue;
      s.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      s.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  const ChartOutline outline = outline_of(s.points, s.triangles);
  ASSERT_TRUE(outline.usable);
  const ChartMask fast = rasterize_outline(outline, 0.0, 10.0, 1 << 20);
  const ChartMask full = rasterize_chart(s.points, s.triangles, 0.0, 10.0, 1 << 20);
  EXPECT_EQ(missing(full.bits, fast.bits), 0);
  EXPECT_FALSE(fast.bits.get(15, 15));  // the hole's centre
  EXPECT_EQ(missing(fast.bits, full.bits), 0);  // axis-aligned edges: exactly the same texels
}

TEST(ChartMask, IntegerRoundingIsStdFloorAndCeil) {
  const double step = std::nextafter(1.0, 2.0) - 1.0;
  for (double v : {-1e6, -2.5, -2.0, -1.5, -1.0, -0.5, -step, -0.0, 0.0, step, 0.5, 1.0, 1.5, 2.0 - step, 2.0,
                   1e6 + 0.25, 2147483646.5, -2147483647.5}) {
    EXPECT_EQ(floor_to_int(v), static_cast<int>(std::floor(v))) << v;
    EXPECT_EQ(ceil_to_int(v), static_cast<int>(std::ceil(v))) << v;
  }
}

TEST(ChartOutline, TrianglesTurningBothWaysAreRefused) {
  Shape s = curved_patch(6);
  std::swap(s.triangles[5][1], s.triangles[5][2]);
  EXPECT_FALSE(outline_of(s.points, s.triangles).usable);
  EXPECT_FALSE(outline_of(s.points, {}).usable);
}

}  // namespace
}  // namespace unfold
