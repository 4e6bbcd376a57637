#pragma once
//! A packed bit image (one bit per texel, rows of 64-bit words) with the few operations the raster packer
//! needs: set, test a mask against it at an offset, OR a mask into it, dilate, and find occupied texels.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

namespace unfold {

class Bitmap {
 public:
  Bitmap() = default;
  Bitmap(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  bool get(int x, int y) const { return (row(y)[x >> 6] >> (x & 63)) & 1u; }
  void set(int x, int y) { row(y)[x >> 6] |= std::uint64_t{1} << (x & 63); }
  //! Sets [x0, x1] on row y (clipped). Inline: a mask's rasterization calls it for every row of every edge.
  void set_run(int y, int x0, int x1) {
    x0 = std::max(x0, 0), x1 = std::min(x1, width_ - 1);
    if (x0 > x1) return;
    std::uint64_t* r = row(y);
    const int w0 = x0 >> 6, w1 = x1 >> 6;
    const std::uint64_t first = ~std::uint64_t{0} << (x0 & 63);
    const std::uint64_t last = ~std::uint64_t{0} >> (63 - (x1 & 63));
    if (w0 == w1) {
      r[w0] |= first & last;
      return;
    }
    r[w0] |= first;
    for (int i = w0 + 1; i < w1; ++i) r[i] = ~std::uint64_t{0};
    r[w1] |= last;
  }
  int longest_clear_run(int y) const;   //!< the longest stretch of clear bits on row y
  //! True when [x, x + length) on row y holds no set bit (length >= 1, x + length <= width()).
  bool clear_span(int y, int x, int length) const {
    const std::uint64_t* r = row(y);
    const int i = x >> 6, j = (x + length - 1) >> 6;
    const std::uint64_t head = ~std::uint64_t{0} << (x & 63);
    const std::uint64_t tail = ~std::uint64_t{0} >> (63 - ((x + length - 1) & 63));
    if (i == j) return (r[i] & head & tail) == 0;
    if (r[i] & head) return false;
    for (int k = i + 1; k < j; ++k)
      if (r[k]) return false;
    return (r[j] & tail) == 0;
  }
  //! The first set (clear) bit in [x, end) on row y, or end when there is none (end <= width()). Inline: the
  //! packer's search calls them for every run it tests.
  int first_set(int y, int x, int end) const { return first_of(y, x, end, 0); }
  int first_clear(int y, int x, int end) const { return first_of(y, x, end, ~std::uint64_t{0}); }

  //! True when no set bit of `mask` placed with its origin at (x, y) meets a set bit here. `first_row` is the
  //! mask row tested first (a hint: the row that collided last time); on a collision it becomes that row.
  bool fits(const Bitmap& mask, int x, int y, int& first_row) const;
  //! ORs `mask` in with its origin at (x, y); the mask must lie inside this bitmap.
  void blit(const Bitmap& mask, int x, int y);
  //! The last set bit in [x0, x1] of row y, or -1.
  int last_set(int y, int x0, int x1) const;
  //! A copy grown by `radius` on every side, with every texel within Chebyshev distance `radius` of a set texel
  //! set (the original sits at offset (radius, radius)).
  Bitmap dilated(int radius) const;

  const std::uint64_t* row(int y) const { return bits_.data() + static_cast<std::size_t>(y) * words_; }
  std::uint64_t* row(int y) { return bits_.data() + static_cast<std::size_t>(y) * words_; }
  int words() const { return words_; }

 private:
  //! The first bit in [x, end) on row y that differs from the bits of `skip` (all clear or all set), or end.
  int first_of(int y, int x, int end, std::uint64_t skip) const {
    if (x >= end) return end;
    const std::uint64_t* r = row(y);
    int i = x >> 6;
    const int last = (end - 1) >> 6;
    std::uint64_t v = (r[i] ^ skip) & (~std::uint64_t{0} << (x & 63));
    while (v == 0 && i < last) v = r[++i] ^ skip;
    return v == 0 ? end : std::min(end, 64 * i + std::countr_zero(v));
  }

  int width_ = 0, height_ = 0, words_ = 0;
  std::vector<std::uint64_t> bits_;
};

}  // namespace unfold
