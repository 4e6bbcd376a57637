#pragma once
//! When and how long the client waits before repeating a request: a bounded number of retries with
//! exponential backoff, the server's Retry-After taking precedence, and a small deterministic jitter
//! (seeded by the caller, e.g. by the input's index) so that a batch's threads do not retry in lockstep.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <thread>

namespace unfold::cli {

struct RetryPolicy {
  int retries = 5;                                    //!< retries after the first attempt; 0 = never retry
  std::chrono::milliseconds first_delay{100};         //!< the wait before the first retry without Retry-After
  std::chrono::milliseconds max_delay{5000};          //!< backoff cap (without Retry-After)
  std::chrono::milliseconds max_retry_after{60'000};  //!< a larger Retry-After is clamped to this
  std::uint64_t jitter_seed = 0;  //!< adds up to 1/4 of the backoff delay, deterministically
  //! How the client waits; tests replace it to record the delays instead of sleeping.
  std::function<void(std::chrono::milliseconds)> sleep = [](std::chrono::milliseconds d) {
    std::this_thread::sleep_for(d);
  };
};

//! The wait before retry number `retry` (0 = the first retry). With a Retry-After (seconds) the wait is
//! exactly that (clamped to max_retry_after); else first_delay * 2^retry capped at max_delay, plus jitter.
std::chrono::milliseconds retry_delay(const RetryPolicy& policy, int retry, std::optional<int> retry_after_s);

//! The delay-seconds form of a Retry-After header value; nullopt when absent or not a non-negative integer
//! (the HTTP-date form is not used by our server and is treated as absent).
std::optional<int> parse_retry_after(std::string_view value);

//! Whether an HTTP status is worth repeating the same request for: 502, 503, 504.
bool is_retryable_status(int status);

}  // namespace unfold::cli
