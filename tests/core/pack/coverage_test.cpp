// The word-scanning search of Coverage against a brute-force scan of every origin on the same placements,
// and the Bitmap row queries it rests on against bit-by-bit answers.
#include "pack/coverage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

namespace unfold {
namespace {

//! A blobby mask: a filled ellipse with a notch, several runs on some rows.
ChartMask blob(int w, int h, int notch) {
  ChartMask m;
  m.bits = Bitmap(w, h);
  const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x - cx) / (w / 2.0), v = (y - cy) / (h / 2.0);
      const bool in_notch = notch > 0 && x > cx - notch / 2.0 && x < cx + notch / 2.0 && y > cy;
      if (u * u + v * v <= 1.0 && !in_notch) m.bits.set(x, y);
    }
  return m;
}

//! The next blob of a random sequence kept in `state`: 4-33 x 3-27 texels, notched up to 5 wide.
ChartMask next_blob(std::uint64_t& state) {
  state = state * 6364136223846793005ull + 1442695040888963407ull;
  const int w = 4 + static_cast<int>((state >> 33) % 30), h = 3 + static_cast<int>((state >> 45) % 25);
  return blob(w, h, static_cast<int>((state >> 20) % 6));
}

bool same_bits(const Bitmap& a, const Bitmap& b) {
  if (a.width() != b.width() || a.height() != b.height()) return false;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      if (a.get(x, y) != b.get(x, y)) return false;
  return true;
}

std::optional<Spot> brute_force(const Bitmap& atlas, const Bitmap& mask, int gap, int lo, int hi, int step) {
  const int w = mask.width(), h = mask.height();
  const int first = (lo + step - 1) / step * step;  // origins on multiples of step
  for (int y = first; y + h - 1 <= hi; y += step)
    for (int x = first; x + w - 1 <= hi; x += step) {
      int row = 0;
      if (atlas.fits(mask, x + gap, y + gap, row)) return Spot{0, x, y};
    }
  return std::nullopt;
}

TEST(Coverage, FindsWhatABruteForceScanFinds) {
  for (int step : {1, 4}) {
    const int resolution = 160, gap = 2, lo = 2, hi = resolution - 3;
    Coverage coverage(resolution, gap);
    Bitmap atlas(resolution + 2 * gap, resolution + 2 * gap);
    std::uint64_t state = 99 + step;
    int placed = 0;
    for (int k = 0; k < 60; ++k) {
      const ChartMask shape = next_blob(state);
      const RotatedMask m = describe_mask(0.0, shape);
      ASSERT_TRUE(same_bits(m.bitmap(), shape.bits)) << "chart " << k;  // the runs are the mask
      const auto expected = brute_force(atlas, shape.bits, gap, lo, hi, step);
      const auto found = coverage.find(m, lo, hi, step, 1 << 30);
      ASSERT_EQ(found.has_value(), expected.has_value()) << "chart " << k;
      const std::atomic<int> unbounded{std::numeric_limits<int>::max()};
      const auto found_shared = coverage.find(m, lo, hi, step, unbounded);  // the overload best_turn uses
      ASSERT_EQ(found_shared.has_value(), expected.has_value()) << "chart " << k;
      if (!found) continue;
      EXPECT_EQ(found->x, expected->x) << "chart " << k;
      EXPECT_EQ(found->y, expected->y) << "chart " << k;
      EXPECT_EQ(found_shared->x, expected->x) << "chart " << k;
      EXPECT_EQ(found_shared->y, expected->y) << "chart " << k;
      const Bitmap dilated = shape.bits.dilated(gap);
      coverage.place(dilated, found->x, found->y);
      atlas.blit(dilated, found->x, found->y);
      ++placed;
    }
    EXPECT_GT(placed, 20);  // the atlas filled up: the later searches ran over a crowded bitmap
  }
}

// best_turn searches for a turn's chords as a mask before it rasterizes the turn: that search must never
// find its spot after the mask's own (so the mask's search can start on its row), and it should rule out
// some bounds that the mask cannot meet either.
TEST(Coverage, AChordMaskNeverFindsItsSpotAfterTheMasks) {
  const int resolution = 160, gap = 2, lo = 2, hi = resolution - 3;
  Coverage coverage(resolution, gap);
  std::uint64_t state = 5;
  int ruled_out = 0, rows_skipped = 0;
  auto before = [](const Spot& a, const Spot& b) { return a.y < b.y || (a.y == b.y && a.x <= b.x); };
  for (int k = 0; k < 60; ++k) {
    const ChartMask shape = next_blob(state);
    const RotatedMask m = describe_mask(0.0, shape);
    const RotatedMask turned = half_turned(m, std::numbers::pi);
    MaskChords chords{m.width, m.height, {}};  // every third run: stretches the mask holds where they are
    for (std::size_t i = 0; i < m.runs.size(); i += 3)
      chords.chords.push_back({m.runs[i].row, m.runs[i].a, m.runs[i].b});
    for (bool half : {false, true}) {
      const RotatedMask& mask = half ? turned : m;
      const auto found = coverage.find(mask, lo, hi, 1, 1 << 30);
      if (!found) continue;
      const RotatedMask stand_in = chord_mask(chords, half);
      const auto probe = coverage.find(stand_in, lo, hi, 1, 1 << 30);
      ASSERT_TRUE(probe.has_value()) << "chart " << k;
      EXPECT_TRUE(before(*probe, *found)) << "chart " << k << (half ? " half turned" : "");
      const auto from_probe = coverage.find(mask, lo, hi, 1, 1 << 30, probe->y);
      ASSERT_TRUE(from_probe.has_value()) << "chart " << k;
      EXPECT_EQ(from_probe->x, found->x) << "chart " << k;
      EXPECT_EQ(from_probe->y, found->y) << "chart " << k;
      rows_skipped += probe->y > lo;
      ruled_out += !coverage.find(stand_in, lo, hi, 1, found->y + mask.height - 1);  // found is the lowest
    }
    const auto placed = coverage.find(m, lo, hi, 1, 1 << 30);
    if (placed) coverage.place(shape.bits.dilated(gap), placed->x, placed->y);
  }
  EXPECT_GT(ruled_out, 5);
  EXPECT_GT(rows_skipped, 20);
}

TEST(Coverage, MaxTopBoundsTheSearch) {
  Coverage coverage(64, 1);
  const RotatedMask m = describe_mask(0.0, blob(10, 10, 0));
  ASSERT_TRUE(coverage.find(m, 1, 62, 1, 11).has_value());
  EXPECT_FALSE(coverage.find(m, 1, 62, 1, 10).has_value());
  const std::atomic<int> reachable{11}, too_low{10};
  EXPECT_TRUE(coverage.find(m, 1, 62, 1, reachable).has_value());
  EXPECT_FALSE(coverage.find(m, 1, 62, 1, too_low).has_value());
}

TEST(Coverage, RunsAreEveryRunOfEveryRowLongestFirst) {
  ChartMask mask;
  mask.bits = Bitmap(10, 2);
  mask.bits.set_run(0, 0, 2), mask.bits.set_run(0, 5, 9), mask.bits.set_run(1, 3, 3);
  const RotatedMask m = describe_mask(0.0, mask);
  ASSERT_EQ(m.runs.size(), 3u);
  EXPECT_EQ(m.runs[0].length(), 5);
  EXPECT_EQ(m.runs[1].length(), 3);
  EXPECT_EQ(m.runs[2].row, 1);
  ASSERT_EQ(m.widest_rows.size(), 2u);  // (row, its longest run), longest first
  EXPECT_EQ(m.widest_rows[0], std::pair(0, 5));
  EXPECT_EQ(m.widest_rows[1], std::pair(1, 1));
}

// A half turn reflects the mask's texels through its center; its runs and widest rows must be what
// describe_mask finds on the reflected bits, in the same order.
TEST(Coverage, AHalfTurnIsTheReflectedMaskDescribed) {
  std::uint64_t state = 5;
  for (int k = 0; k < 30; ++k) {
    ChartMask mask;
    const int w = 1 + k * 9, h = 1 + k * 5;
    mask.bits = Bitmap(w, h);
    mask.shift = Eigen::Vector2d(0.25 * k, 0.5);
    for (int y = 0; y < h; ++y)
      for (int runs = 0; runs < 3; ++runs) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        const int a = static_cast<int>((state >> 33) % w), length = 1 + static_cast<int>((state >> 45) % 4);
        mask.bits.set_run(y, a, a + length - 1);  // ties of length on a row and across rows
      }
    ChartMask reflected;
    reflected.bits = Bitmap(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (mask.bits.get(x, y)) reflected.bits.set(w - 1 - x, h - 1 - y);
    const RotatedMask turned = half_turned(describe_mask(0.5, mask), 0.5 + std::numbers::pi);
    const RotatedMask expected = describe_mask(0.5 + std::numbers::pi, reflected);
    EXPECT_EQ(turned.rotation, expected.rotation);
    EXPECT_EQ(turned.shift, Eigen::Vector2d(w, h) - mask.shift);
    ASSERT_EQ(turned.width, w);
    ASSERT_EQ(turned.height, h);
    EXPECT_TRUE(same_bits(turned.bitmap(), reflected.bits));
    ASSERT_EQ(turned.runs.size(), expected.runs.size());
    for (std::size_t i = 0; i < turned.runs.size(); ++i) {
      EXPECT_EQ(turned.runs[i].row, expected.runs[i].row) << "run " << i;
      EXPECT_EQ(turned.runs[i].a, expected.runs[i].a) << "run " << i;
      EXPECT_EQ(turned.runs[i].b, expected.runs[i].b) << "run " << i;
    }
    EXPECT_EQ(turned.widest_rows, expected.widest_rows) << "mask " << w << " x " << h;
  }
}

// The half-turned mask must hold the chart turned by the further half turn and placed by its shift, as
// Placement::apply places it: every point of every triangle lands on a set texel.
TEST(Coverage, AHalfTurnedMaskHoldsTheHalfTurnedChart) {
  const std::vector<Eigen::Vector2d> points = {{0, 0}, {1, 0}, {1.3, 0.7}, {0.4, 1.1}, {-0.2, 0.5}};
  const std::vector<std::array<std::uint32_t, 3>> triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  for (double turn : {0.0, 0.3, 1.9, 4.0})
    for (double scale : {7.0, 23.5, 61.25}) {
      const RotatedMask m = describe_mask(turn, rasterize_chart(points, triangles, turn, scale, 1000));
      const RotatedMask turned = half_turned(m, turn + std::numbers::pi);
      const Bitmap bits = turned.bitmap();
      const double c = std::cos(turned.rotation), s = std::sin(turned.rotation);
      std::uint64_t state = 3;
      for (int k = 0; k < 2000; ++k) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        double u = static_cast<double>(state >> 40) / (1 << 24);
        double v = static_cast<double>((state >> 16) & 0xffffff) / (1 << 24);
        if (u + v > 1) u = 1 - u, v = 1 - v;
        const auto& t = triangles[k % triangles.size()];
        const Eigen::Vector2d p =
            points[t[0]] + u * (points[t[1]] - points[t[0]]) + v * (points[t[2]] - points[t[0]]);
        const Eigen::Vector2d q = turned_point(p, c, s, scale) + turned.shift;
        const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y()));
        ASSERT_TRUE(x >= 0 && y >= 0 && x < turned.width && y < turned.height);
        EXPECT_TRUE(bits.get(x, y)) << "turn " << turn << " scale " << scale << " point " << k;
      }
    }
}

// widest_rows keeps 32 rows: on masks with hundreds of rows and many ties it must be the first 32 of all
// rows with a run, sorted longest first and by row among equals.
TEST(Coverage, WidestRowsAreTheLongestRowsFirstTiesByRow) {
  std::uint64_t state = 17;
  for (int k = 0; k < 40; ++k) {
    ChartMask mask;
    const int w = 1 + k * 7, h = 1 + k * 11;
    mask.bits = Bitmap(w, h);
    for (int y = 0; y < h; ++y) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      if ((state >> 60) == 0) continue;  // some rows empty
      const int a = static_cast<int>((state >> 33) % w),
                length = 1 + static_cast<int>((state >> 45) % (k % 3 == 0 ? 3 : w));
      mask.bits.set_run(y, a, a + length - 1);
    }
    const RotatedMask m = describe_mask(0.0, mask);
    std::vector<std::pair<int, int>> expected;
    for (int y = 0; y < h; ++y) {
      int longest = 0;
      for (const MaskRun& r : m.runs)
        if (r.row == y) longest = std::max(longest, r.length());
      if (longest > 0) expected.emplace_back(y, longest);
    }
    std::stable_sort(expected.begin(), expected.end(), [](auto p, auto q) { return p.second > q.second; });
    expected.resize(std::min<std::size_t>(expected.size(), 32));
    EXPECT_EQ(m.widest_rows, expected) << "mask " << w << " x " << h;
    for (std::size_t i = 1; i < m.runs.size(); ++i) {  // runs: longest first, then by row and column
      const MaskRun &p = m.runs[i - 1], &q = m.runs[i];
      EXPECT_TRUE(p.length() > q.length() ||
                  (p.length() == q.length() && std::pair(p.row, p.a) < std::pair(q.row, q.a)));
    }
  }
}

TEST(Bitmap, SetRunSetsExactlyTheRangeAcrossWords) {
  for (auto [x0, x1] : {std::pair{0, 0}, {3, 70}, {63, 64}, {64, 127}, {5, 199}, {-4, 2}, {190, 250}}) {
    Bitmap b(200, 1);
    b.set_run(0, x0, x1);
    for (int x = 0; x < 200; ++x) EXPECT_EQ(b.get(x, 0), x >= x0 && x <= x1) << x0 << ".." << x1 << " at " << x;
  }
}

//! Rows of 200 bits (four words) with stretches of every length, some crossing word boundaries.
Bitmap striped_rows() {
  Bitmap b(200, 8);
  std::uint64_t state = 7;
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width();) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const int length = 1 + static_cast<int>((state >> 33) % (y < 4 ? 9 : 90));
      if ((state >> 60) & 1) b.set_run(y, x, x + length - 1);
      x += length;
    }
  b.set_run(7, 0, 199);  // a full row
  return b;
}

TEST(Bitmap, RowQueriesAgreeWithBitByBit) {
  const Bitmap b = striped_rows();
  for (int y = 0; y < b.height(); ++y) {
    int longest = 0, current = 0;
    for (int x = 0; x < b.width(); ++x)
      current = b.get(x, y) ? 0 : current + 1, longest = std::max(longest, current);
    EXPECT_EQ(b.longest_clear_run(y), longest) << "row " << y;
    for (int x = 0; x < b.width(); ++x)
      for (int end : {x + 1, std::min(x + 13, 200), std::min(x + 70, 200), 200}) {
        int set = x, clear = x;
        while (set < end && !b.get(set, y)) ++set;
        while (clear < end && b.get(clear, y)) ++clear;
        ASSERT_EQ(b.first_set(y, x, end), set) << y << " " << x << " " << end;
        ASSERT_EQ(b.first_clear(y, x, end), clear) << y << " " << x << " " << end;
        ASSERT_EQ(b.clear_span(y, x, end - x), set == end) << y << " " << x << " " << end;
      }
  }
}

}  // namespace
}  // namespace unfold
