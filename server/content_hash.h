#pragma once
//! The identity of a request for idempotency: SHA-256 over the input bytes and the canonical options JSON
//! (to_json(JobOptions)), so that the same model with the same options maps to the job that computed it.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace unfold::server {

//! 64 lowercase hex digits; the two parts are length-prefixed so that no two (input, options) pairs collide
//! by shifting bytes from one to the other.
std::string content_hash(std::span<const std::uint8_t> input, std::string_view canonical_options);

//! True when `a` equals `b`, in time that depends only on their lengths (for API keys).
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace unfold::server
