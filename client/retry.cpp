#include "client/retry.h"

#include <algorithm>
#include <charconv>

namespace unfold::cli {
namespace {

// splitmix64: a well-mixed 64-bit value from a seed, for the jitter.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

std::chrono::milliseconds retry_delay(const RetryPolicy& policy, int retry,
                                      std::optional<int> retry_after_s) {
  using std::chrono::milliseconds;
  if (retry_after_s)
    return std::min<milliseconds>(milliseconds(std::int64_t{*retry_after_s} * 1000), policy.max_retry_after);
  milliseconds delay = policy.first_delay;
  for (int i = 0; i < retry && delay < policy.max_delay; ++i) delay *= 2;
  delay = std::min(delay, policy.max_delay);
  const auto quarter = static_cast<std::uint64_t>(delay.count() / 4);
  if (quarter > 0)
    delay +=
        milliseconds(mix(policy.jitter_seed * 1000003u + static_cast<std::uint64_t>(retry)) % (quarter + 1));
  return delay;
}

std::optional<int> parse_retry_after(std::string_view value) {
  while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
  while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.remove_suffix(1);
  int seconds = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), seconds);
  if (value.empty() || ec != std::errc() || end != value.data() + value.size() || seconds < 0)
    return std::nullopt;
  return seconds;
}

bool is_retryable_status(int status) { return status == 502 || status == 503 || status == 504; }

}  // namespace unfold::cli
