#pragma once
//! A map from 32-bit indices to 32-bit indices in one flat table (open addressing, linear probing): what a
//! chart or patch needs to renumber its mesh vertices and faces locally. std::unordered_map allocated a
//! node per key, 27k allocations to renumber the charts of a 9k-triangle torus.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <utility>
#include <vector>

namespace unfold {

class IndexMap {
 public:
  static constexpr std::uint32_t kAbsent = 0xFFFFFFFFu;  //!< find()'s answer for a key not in the map

  //! A map that holds `expected` keys without growing.
  explicit IndexMap(std::size_t expected = 0) { rehash(capacity_for(expected)); }

  //! Maps `key` (any value but kAbsent) to `value` unless it is mapped already: (its value, whether added).
  std::pair<std::uint32_t, bool> emplace(std::uint32_t key, std::uint32_t value) {
    if (2 * (size_ + 1) > slots_.size()) rehash(2 * slots_.size());
    Slot& slot = slots_[probe(key)];
    if (slot.key == key) return {slot.value, false};
    slot = Slot{key, value};
    ++size_;
    return {value, true};
  }

  //! The value of `key`, or kAbsent.
  std::uint32_t find(std::uint32_t key) const {
    const Slot& slot = slots_[probe(key)];
    return slot.key == key ? slot.value : kAbsent;
  }

  std::size_t size() const { return size_; }

 private:
  struct Slot {
    std::uint32_t key = kAbsent, value = kAbsent;
  };
  std::vector<Slot> slots_;  //!< a power of two, at most half full
  std::size_t size_ = 0;
  int shift_ = 0;  //!< 64 - log2(slots)

  static std::size_t capacity_for(std::size_t keys) {
    return std::bit_ceil(std::max<std::size_t>(16, 2 * keys));
  }

  //! The slot holding `key`, or the empty slot where it would go.
  std::size_t probe(std::uint32_t key) const {
    const std::size_t mask = slots_.size() - 1;
    // Fibonacci hashing: consecutive indices, the common keys here, spread over the table.
    std::size_t i = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
    while (slots_[i].key != key && slots_[i].key != kAbsent) i = (i + 1) & mask;
    return i;
  }

  void rehash(std::size_t slots) {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(slots, Slot{});
    shift_ = 64 - std::countr_zero(slots);
    for (const Slot& slot : old)
      if (slot.key != kAbsent) slots_[probe(slot.key)] = slot;
  }
};

}  // namespace unfold
