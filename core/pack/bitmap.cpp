#include "pack/bitmap.h"

#include <algorithm>
#include <bit>

namespace unfold {
namespace {

//! dst |= src shifted towards higher bit indices by `shift` (>= 0), for rows of `words` words.
void or_shifted_up(std::uint64_t* dst, const std::uint64_t* src, int words, int shift) {
  const int w = shift >> 6, b = shift & 63;
  for (int i = words - 1; i >= w; --i) {
    std::uint64_t v = src[i - w] << b;
    if (b != 0 && i - w - 1 >= 0) v |= src[i - w - 1] >> (64 - b);
    dst[i] |= v;
  }
}

//! dst |= src shifted towards lower bit indices by `shift` (>= 0).
void or_shifted_down(std::uint64_t* dst, const std::uint64_t* src, int words, int shift) {
  const int w = shift >> 6, b = shift & 63;
  for (int i = 0; i + w < words; ++i) {
    std::uint64_t v = src[i + w] >> b;
    if (b != 0 && i + w + 1 < words) v |= src[i + w + 1] << (64 - b);
    dst[i] |= v;
  }
}

}  // namespace

Bitmap::Bitmap(int width, int height)
    : width_(width), height_(height), words_((width + 63) / 64),
      bits_(static_cast<std::size_t>(words_) * std::max(height, 0), 0) {}

int Bitmap::longest_clear_run(int y) const {
  const std::uint64_t* r = row(y);
  int best = 0, current = 0;
  for (int i = 0; i < words_; ++i) {
    const int bits = std::min(64, width_ - 64 * i);
    const std::uint64_t v = r[i];
    for (int b = 0; b < bits;) {  // run by run: a clear stretch, then a set one
      const std::uint64_t clear_from = v >> b, set_from = ~v >> b;
      const int clear = std::min(clear_from == 0 ? 64 : std::countr_zero(clear_from), bits - b);
      current += clear, b += clear;
      if (b >= bits) break;
      best = std::max(best, current), current = 0;
      b += std::min(set_from == 0 ? 64 : std::countr_zero(set_from), bits - b);
    }
  }
  return std::max(best, current);
}

bool Bitmap::fits(const Bitmap& mask, int x, int y, int& first_row) const {
  const int w = x >> 6, b = x & 63;
  const int h = mask.height();
  for (int k = 0, j = first_row; k < h; ++k, j = j + 1 == h ? 0 : j + 1) {
    const std::uint64_t* m = mask.row(j);
    const std::uint64_t* a = row(y + j) + w;
    const int n = mask.words(), avail = words_ - w;
    for (int i = 0; i < n; ++i) {
      if (m[i] == 0) continue;
      if (i < avail && (a[i] & (m[i] << b))) return first_row = j, false;
      if (b != 0 && i + 1 < avail && (a[i + 1] & (m[i] >> (64 - b)))) return first_row = j, false;
    }
  }
  return true;
}

void Bitmap::blit(const Bitmap& mask, int x, int y) {
  const int w = x >> 6, b = x & 63;
  for (int j = 0; j < mask.height(); ++j) {
    const std::uint64_t* m = mask.row(j);
    std::uint64_t* a = row(y + j) + w;
    const int avail = words_ - w;
    for (int i = 0; i < mask.words(); ++i) {
      if (m[i] == 0) continue;
      if (i < avail) a[i] |= m[i] << b;
      if (b != 0 && i + 1 < avail) a[i + 1] |= m[i] >> (64 - b);
    }
  }
}

int Bitmap::last_set(int y, int x0, int x1) const {
  x0 = std::max(x0, 0), x1 = std::min(x1, width_ - 1);
  if (x0 > x1) return -1;
  const std::uint64_t* r = row(y);
  for (int i = x1 >> 6; i >= (x0 >> 6); --i) {
    std::uint64_t v = r[i];
    if (i == (x1 >> 6) && (x1 & 63) != 63) v &= (std::uint64_t{1} << ((x1 & 63) + 1)) - 1;
    if (i == (x0 >> 6)) v &= ~std::uint64_t{0} << (x0 & 63);
    if (v != 0) return 64 * i + 63 - std::countl_zero(v);
  }
  return -1;
}

Bitmap Bitmap::dilated(int radius) const {
  Bitmap out(width_ + 2 * radius, height_ + 2 * radius);
  out.blit(*this, radius, radius);
  if (radius == 0) return out;
  std::vector<std::uint64_t> tmp(out.words_);
  for (int y = radius; y < radius + height_; ++y) {  // horizontal: grow each row by doubling shifts
    std::uint64_t* r = out.row(y);
    for (int done = 0; done < radius;) {
      const int step = std::min(done + 1, radius - done);
      std::copy(r, r + out.words_, tmp.begin());
      or_shifted_up(r, tmp.data(), out.words_, step);
      or_shifted_down(r, tmp.data(), out.words_, step);
      done += step;
    }
  }
  Bitmap grown = out;  // vertical: each row is the OR of the rows within `radius`
  for (int y = 0; y < out.height_; ++y) {
    std::uint64_t* dst = grown.row(y);
    std::fill(dst, dst + out.words_, 0);
    const int lo = std::max(0, y - radius), hi = std::min(out.height_ - 1, y + radius);
    for (int k = lo; k <= hi; ++k) {
      const std::uint64_t* src = out.row(k);
      for (int i = 0; i < out.words_; ++i) dst[i] |= src[i];
    }
  }
  return grown;
}

}  // namespace unfold
