// bucket_sort and bucket_sorted order as std::sort does; counting_sort as std::stable_sort on the key;
// group_indices groups indices by key, in index order, skipping some.
#include "common/bucket_sort.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace unfold {
namespace {

TEST(BucketSort, OrdersAsStdSortDoes) {
  std::vector<std::pair<std::uint32_t, int>> records;
  std::uint64_t state = 3;
  for (int i = 0; i < 500; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    records.emplace_back(static_cast<std::uint32_t>((state >> 33) % 17),
                         static_cast<int>((state >> 45) % 100));
  }
  auto expected = records;
  std::sort(expected.begin(), expected.end());
  bucket_sort(
      records, 17, [](const auto& r) { return std::size_t{r.first}; }, std::less<>());
  EXPECT_EQ(records, expected);
}

TEST(BucketSorted, MakesTheRecordsInStdSortsOrderFromTwoRuns) {
  int runs = 0;
  auto emit = [&runs](const auto& sink) {
    ++runs;
    std::uint64_t state = 11;
    for (int i = 0; i < 500; ++i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      sink(std::pair<std::uint32_t, int>{static_cast<std::uint32_t>((state >> 33) % 17),
                                         static_cast<int>((state >> 45) % 100)});
    }
  };
  std::vector<std::pair<std::uint32_t, int>> expected;
  emit([&](const auto& r) { expected.push_back(r); });
  std::sort(expected.begin(), expected.end());
  runs = 0;
  const auto sorted = bucket_sorted<std::pair<std::uint32_t, int>>(
      17, emit, [](const auto& r) { return std::size_t{r.first}; }, std::less<>());
  EXPECT_EQ(sorted, expected);
  EXPECT_EQ(runs, 2);  // one to count, one to place
}

TEST(CountingSort, OrdersByKeyKeepingTheOrderWithinAKey) {
  std::vector<std::pair<std::uint32_t, int>> records;
  std::uint64_t state = 5;
  for (int i = 0; i < 500; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    records.emplace_back(static_cast<std::uint32_t>((state >> 33) % 17), i);
  }
  auto expected = records;
  std::stable_sort(expected.begin(), expected.end(), [](auto a, auto b) { return a.first < b.first; });
  counting_sort(records, 17, [](const auto& r) { return std::size_t{r.first}; });
  EXPECT_EQ(records, expected);
}

TEST(GroupIndices, GroupsByKeyInIndexOrderAndSkips) {
  // Key of i: i % 4, except every index divisible by 5, which belongs to no group.
  const IndexGroups g = group_indices(20, 4, [](std::size_t i) { return i % 5 == 0 ? kSkipIndex : i % 4; });
  ASSERT_EQ(g.start, (std::vector<std::uint32_t>{0, 4, 8, 12, 16}));
  EXPECT_EQ(g.items, (std::vector<std::uint32_t>{4, 8, 12, 16, 1, 9, 13, 17, 2, 6, 14, 18, 3, 7, 11, 19}));
}

}  // namespace
}  // namespace unfold
