// IndexMap maps as std::unordered_map does, through growth past its expected size.
#include "common/index_map.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <unordered_map>

namespace unfold {
namespace {

TEST(IndexMap, MapsAsUnorderedMapDoesWhileItGrows) {
  IndexMap map(4);  // expects 4 keys, gets hundreds
  std::unordered_map<std::uint32_t, std::uint32_t> reference;
  std::uint64_t state = 7;
  for (std::uint32_t i = 0; i < 2000; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    // Few distinct keys, so that many emplaces find their key mapped already; some near the top of the range.
    const std::uint32_t key = (state >> 40) % 2
                                  ? static_cast<std::uint32_t>((state >> 33) % 700)
                                  : 0xFFFFFFFEu - static_cast<std::uint32_t>((state >> 33) % 50);
    const auto [value, added] = map.emplace(key, i);
    const auto [it, reference_added] = reference.emplace(key, i);
    ASSERT_EQ(added, reference_added) << "key " << key;
    ASSERT_EQ(value, it->second) << "key " << key;
  }
  EXPECT_EQ(map.size(), reference.size());
  for (std::uint32_t key = 0; key < 800; ++key) {
    const auto it = reference.find(key);
    EXPECT_EQ(map.find(key), it == reference.end() ? IndexMap::kAbsent : it->second) << "key " << key;
  }
  EXPECT_EQ(map.find(0xFFFFFFFEu - 60), IndexMap::kAbsent);
}

}  // namespace
}  // namespace unfold
