#include "pack/coverage.h"

#include <algorithm>
#include <bit>
#include <tuple>

#include "common/bucket_sort.h"

namespace unfold {
namespace {

constexpr std::size_t kWidestRows = 32;  //!< rows_can_hold tests this many rows: a filter, not the test

int align_up(int v, int step) { return (v + step - 1) & ~(step - 1); }  // step: a power of two

}  // namespace

RotatedMask describe_mask(double rotation, ChartMask mask) {
  RotatedMask m;
  m.rotation = rotation;
  m.mask = std::move(mask);
  const Bitmap& bits = m.mask.bits;
  std::vector<int> longest(bits.height(), 0);
  for (int y = 0; y < bits.height(); ++y) {
    const std::uint64_t* row = bits.row(y);
    int x = 0;
    while (x < bits.width()) {  // word by word: the next set bit, then the end of its run
      const int w = x >> 6;
      const std::uint64_t set = row[w] & (~std::uint64_t{0} << (x & 63));
      if (set == 0) {
        x = (w + 1) << 6;
        continue;
      }
      const int a = (w << 6) + std::countr_zero(set);
      int e = a;  // one past the run's last bit
      for (int v = a >> 6; v < bits.words(); ++v) {
        const std::uint64_t clear = ~row[v] & (v == (a >> 6) ? ~std::uint64_t{0} << (a & 63) : ~std::uint64_t{0});
        if (clear != 0) {
          e = (v << 6) + std::countr_zero(clear);
          break;
        }
        e = (v + 1) << 6;
      }
      e = std::min(e, bits.width());
      m.runs.push_back(MaskRun{y, a, e - 1});
      longest[y] = std::max(longest[y], e - a);
      x = e;
    }
  }
  // Longest first, then by row and column (the order they were found in), bucketed on the length.
  const int width = bits.width();
  bucket_sort(m.runs, static_cast<std::size_t>(width), [width](const MaskRun& r) { return width - r.length(); },
              [](const MaskRun& p, const MaskRun& q) {
                return std::tuple(-p.length(), p.row, p.a) < std::tuple(-q.length(), q.row, q.a);
              });
  for (int y = 0; y < bits.height(); ++y)
    if (longest[y] > 0) m.widest_rows.emplace_back(y, longest[y]);
  std::stable_sort(m.widest_rows.begin(), m.widest_rows.end(),
                   [](const auto& p, const auto& q) { return p.second > q.second; });
  m.widest_rows.resize(std::min(m.widest_rows.size(), kWidestRows));
  return m;
}

Coverage::Coverage(int resolution, int gap)
    : gap_(gap), width_(resolution + 2 * gap), bits_(width_, width_), free_run_(width_, width_) {}

void Coverage::place(const Bitmap& dilated, int x, int y) {
  bits_.blit(dilated, x, y);
  for (int r = y; r < y + dilated.height(); ++r) free_run_[r] = bits_.longest_clear_run(r);
}

bool Coverage::rows_can_hold(const RotatedMask& m, int y) const {
  for (const auto& [row, length] : m.widest_rows)  // the first row usually decides
    if (free_run_[y + row + gap_] < length) return false;
  return true;
}

int Coverage::next_by_runs(const RotatedMask& m, int& hint, int x, int y, int step) const {
  const int n = static_cast<int>(m.runs.size());
  for (int k = 0, i = hint; k < n; ++k, i = i + 1 == n ? 0 : i + 1) {
    const MaskRun& r = m.runs[i];
    const int row = y + r.row + gap_;
    int t = x + r.a + gap_;  // the atlas texel under the run's first texel
    if (bits_.clear_span(row, t, r.length())) continue;
    // The run meets a set stretch: go past it.
    t = bits_.first_clear(row, bits_.first_set(row, t, t + r.length()), width_);
    hint = i;
    return align_up(t - gap_ - r.a, step);
  }
  return x;
}

std::optional<Spot> Coverage::find(const RotatedMask& m, int lo, int hi, int step, int max_top) const {
  const Bitmap& bits = m.mask.bits;
  const int w = bits.width(), h = bits.height();
  int hint = 0;
  for (int y = align_up(lo, step); y + h - 1 <= hi && y + h <= max_top; y += step) {
    if (!rows_can_hold(m, y)) continue;
    for (int x = align_up(lo, step); x + w - 1 <= hi;) {
      const int next = next_by_runs(m, hint, x, y, step);
      if (next == x) return Spot{0, x, y};
      x = next;
    }
  }
  return std::nullopt;
}

}  // namespace unfold
