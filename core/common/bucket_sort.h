#pragma once
//! Sorting big record arrays (one record per corner, edge or mask row, millions on large meshes) in linear
//! time: a counting pass on a small leading key, then each bucket alone. The result is exactly std::sort's
//! whenever `less` orders by that key first and is a strict total order, so every figure stays bit-identical.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace unfold {

//! Sorts `records` by `less`, where key(r) < buckets and key(a) < key(b) implies less(a, b).
template <class T, class Key, class Less>
void bucket_sort(std::vector<T>& records, std::size_t buckets, Key key, Less less) {
  std::vector<std::uint32_t> start(buckets + 1, 0);
  for (const T& r : records) ++start[key(r) + 1];
  for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  std::vector<T> sorted(records.size());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const T& r : records) sorted[fill[key(r)]++] = r;
  for (std::size_t b = 0; b < buckets; ++b)
    if (start[b + 1] - start[b] > 1) std::sort(sorted.begin() + start[b], sorted.begin() + start[b + 1], less);
  records = std::move(sorted);
}

}  // namespace unfold
