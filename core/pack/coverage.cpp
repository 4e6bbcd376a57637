#include "pack/coverage.h"

#include <algorithm>
#include <bit>
#include <utility>
#include <vector>

#include "common/bucket_sort.h"

namespace unfold {
namespace {

constexpr std::size_t kWidestRows = 32;  //!< rows_can_hold tests this many rows: a filter, not the test

//! The kWidestRows rows with the longest runs (`longest`, per row, at most `width`), longest first, ties by
//! row. A histogram of the lengths gives the shortest length that makes the cut, so that only the rows kept
//! are sorted (a mask has hundreds of rows; this was a tenth of the packer's time on small meshes).
std::vector<std::pair<int, int>> widest_rows(const std::vector<int>& longest, int width) {
  std::vector<std::size_t> rows_of_length(static_cast<std::size_t>(width) + 1, 0);
  for (int length : longest) ++rows_of_length[length];
  int cut = width;  // lowered while the rows longer than it leave room, never below 1 (empty rows stay out)
  std::size_t longer = 0;  // rows longer than the cut: fewer than kWidestRows
  while (cut > 1 && longer + rows_of_length[cut] < kWidestRows) longer += rows_of_length[cut--];
  // Every row longer than the cut, and of those at the cut the lowest that fill up to kWidestRows: a
  // rectangle's rows all tie, and only its first rows are wanted.
  std::size_t ties = kWidestRows - longer;
  std::vector<std::pair<int, int>> out;
  out.reserve(kWidestRows);
  for (int y = 0; y < static_cast<int>(longest.size()); ++y)
    if (longest[y] > cut || (longest[y] == cut && ties > 0 && ties--)) out.emplace_back(y, longest[y]);
  std::sort(out.begin(), out.end(), [](const auto& p, const auto& q) {
    return p.second != q.second ? p.second > q.second : p.first < q.first;
  });
  return out;
}

}  // namespace

RotatedMask describe_mask(double rotation, ChartMask mask) {
  RotatedMask m;
  m.rotation = rotation;
  const Bitmap bits = std::move(mask.bits);
  m.shift = mask.shift;
  m.width = bits.width(), m.height = bits.height();
  std::vector<int> longest(bits.height(), 0);
  m.runs.reserve(2 * static_cast<std::size_t>(bits.height()));  // a round chart has one run a row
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
  // Longest first, then by row and column: the order they were found in, kept by a stable counting sort.
  const int width = bits.width();
  counting_sort(m.runs, static_cast<std::size_t>(width),
                [width](const MaskRun& r) { return width - r.length(); });
  m.widest_rows = widest_rows(longest, width);
  return m;
}

RotatedMask half_turned(const RotatedMask& m, double rotation) {
  RotatedMask out;
  out.rotation = rotation;
  const int w = m.width, h = m.height;
  out.width = w, out.height = h;
  out.shift = Eigen::Vector2d(w, h) - m.shift;  // texel t of m lands on (w, h) - t
  std::vector<int> longest(h, 0);
  out.runs.reserve(m.runs.size());
  for (const MaskRun& r : m.runs) {
    const MaskRun turned{h - 1 - r.row, w - 1 - r.b, w - 1 - r.a};
    longest[turned.row] = std::max(longest[turned.row], turned.length());
    out.runs.push_back(turned);
  }
  // m's runs of one length go by row and column, so the reflected ones go the other way round.
  for (auto from = out.runs.begin(); from != out.runs.end();) {
    const auto to =
        std::find_if(from, out.runs.end(), [&](const MaskRun& r) { return r.length() != from->length(); });
    std::reverse(from, to);
    from = to;
  }
  out.widest_rows = widest_rows(longest, w);
  return out;
}

RotatedMask chord_mask(const MaskChords& chords, bool half_turn) {
  RotatedMask out;
  out.width = chords.width, out.height = chords.height;
  for (const MaskChord& c : chords.chords) {  // longest first, as a mask's runs and widest rows go
    const MaskRun run =
        half_turn ? MaskRun{chords.height - 1 - c.row, chords.width - 1 - c.b, chords.width - 1 - c.a}
                  : MaskRun{c.row, c.a, c.b};
    out.runs.push_back(run);
    out.widest_rows.emplace_back(run.row, run.length());
  }
  return out;
}

Bitmap RotatedMask::bitmap() const {
  Bitmap out(width, height);
  for (const MaskRun& r : runs) out.set_run(r.row, r.a, r.b);
  return out;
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

template <class Bound>
std::optional<Spot> Coverage::find_below(const RotatedMask& m, int lo, int hi, int step, const Bound& max_top,
                                         int first_row) const {
  const int w = m.width, h = m.height;
  int hint = 0;
  for (int y = align_up(std::max(lo, first_row), step); y + h - 1 <= hi && y + h <= max_top(); y += step) {
    if (!rows_can_hold(m, y)) continue;
    for (int x = align_up(lo, step); x + w - 1 <= hi;) {
      const int next = next_by_runs(m, hint, x, y, step);
      if (next == x) return Spot{0, x, y};
      x = next;
    }
  }
  return std::nullopt;
}

std::optional<Spot> Coverage::find(const RotatedMask& m, int lo, int hi, int step, int max_top,
                                   int first_row) const {
  return find_below(
      m, lo, hi, step, [max_top] { return max_top; }, first_row);
}

std::optional<Spot> Coverage::find(const RotatedMask& m, int lo, int hi, int step,
                                   const std::atomic<int>& max_top, int first_row) const {
  return find_below(
      m, lo, hi, step, [&max_top] { return max_top.load(std::memory_order_relaxed); }, first_row);
}

}  // namespace unfold
