#pragma once
//! Sorting big record arrays (one record per corner, edge or mask row, millions on large meshes) in linear
//! time: a counting pass on a small leading key, then each bucket alone. bucket_sort's result is exactly
//! std::sort's whenever `less` orders by that key first and is a strict total order, so every figure stays
//! bit-identical. counting_sort is the counting pass alone, for records already in order within a key, and
//! group_indices the same for indices.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace unfold {

//! The records `emit` makes, put in order of key(r) < buckets and kept in the order made within a key (a
//! stable counting pass), each made straight into its place: emit(sink) runs twice (to count, then to place)
//! and must pass sink the same records in the same order both times. `start` becomes where each key's records
//! start, and the end (buckets + 1 offsets).
template <class T, class Emit, class Key>
std::vector<T> bucket_placed(std::size_t buckets, const Emit& emit, Key key,
                             std::vector<std::uint32_t>& start) {
  start.assign(buckets + 1, 0);
  emit([&](const T& r) { ++start[key(r) + 1]; });
  for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  std::vector<T> out(start[buckets]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  emit([&](const T& r) { out[fill[key(r)]++] = r; });
  return out;
}

//! Sorts `records` by key(r) < buckets alone, keeping the order of records with equal keys (a stable counting
//! sort): bucket_sort's result when the records already come in `less` order within each key. Returns where
//! each key's records start, and the end (buckets + 1 offsets).
template <class T, class Key>
std::vector<std::uint32_t> counting_sort(std::vector<T>& records, std::size_t buckets, Key key) {
  std::vector<std::uint32_t> start;
  auto emit = [&records](const auto& sink) {
    for (const T& r : records) sink(r);
  };
  records = bucket_placed<T>(buckets, emit, key, start);
  return start;
}

//! Sorts each bucket records[start[b] .. start[b + 1]) by `less` on its own.
template <class T, class Less>
void sort_buckets(std::vector<T>& records, const std::vector<std::uint32_t>& start, Less less) {
  for (std::size_t b = 0; b + 1 < start.size(); ++b)
    if (start[b + 1] - start[b] > 1)
      std::sort(records.begin() + start[b], records.begin() + start[b + 1], less);
}

//! Sorts `records` by `less`, where key(r) < buckets and key(a) < key(b) implies less(a, b).
template <class T, class Key, class Less>
void bucket_sort(std::vector<T>& records, std::size_t buckets, Key key, Less less) {
  sort_buckets(records, counting_sort(records, buckets, key), less);
}

//! The records `emit` makes, in bucket_sort's order, each made straight into its bucket: emit(sink) runs
//! twice (to count, then to place) and must pass sink the same records in the same order both times. The
//! records are held once, where a vector made first and then bucket_sorted is held twice: a 1.4M-triangle
//! mesh's 4.2M seam records are 100 MB, each time in fresh pages.
template <class T, class Emit, class Key, class Less>
std::vector<T> bucket_sorted(std::size_t buckets, const Emit& emit, Key key, Less less) {
  std::vector<std::uint32_t> start;
  std::vector<T> out = bucket_placed<T>(buckets, emit, key, start);
  sort_buckets(out, start, less);
  return out;
}

//! Indices 0 .. n-1 grouped by a small key, in index order within a group (a counting pass): group k is
//! items[start[k] .. start[k + 1]). For records that only need grouping, this moves 4-byte indices where a
//! sort would move the records.
struct IndexGroups {
  std::vector<std::uint32_t> start;  //!< keys + 1 offsets into items
  std::vector<std::uint32_t> items;
};

//! key(i) < keys, or kSkipIndex for an index that belongs to no group.
inline constexpr std::size_t kSkipIndex = ~std::size_t{0};
template <class Key>
IndexGroups group_indices(std::size_t n, std::size_t keys, Key key) {
  IndexGroups g;
  g.start.assign(keys + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (const std::size_t k = key(i); k != kSkipIndex) ++g.start[k + 1];
  for (std::size_t k = 0; k < keys; ++k) g.start[k + 1] += g.start[k];
  g.items.resize(g.start[keys]);
  std::vector<std::uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (const std::size_t k = key(i); k != kSkipIndex) g.items[fill[k]++] = static_cast<std::uint32_t>(i);
  return g;
}

}  // namespace unfold
