//! libFuzzer target: parse_job_options on the input read as JSON (any JSON value, object or not) and as
//! "key=value" lines (the query-parameter form). Whatever parses must round-trip: parsing to_json(options)
//! succeeds and gives the same canonical JSON; whatever fails must have a message that serializes as JSON.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "pipeline/job_options.h"

namespace {

void check_round_trip(const unfold::Result<unfold::JobOptions>& parsed) {
  if (!parsed) {
    // The message goes into a JSON error body: it must serialize (throws on invalid UTF-8).
    (void)nlohmann::json(parsed.error().message).dump();
    return;
  }
  const nlohmann::json canonical = unfold::to_json(*parsed);
  auto again = unfold::parse_job_options(canonical);
  if (!again || unfold::to_json(*again) != canonical) __builtin_trap();
}

std::map<std::string, std::string> key_value_lines(std::string_view text) {
  std::map<std::string, std::string> pairs;
  while (!text.empty()) {
    const auto end = text.find('\n');
    const auto line = text.substr(0, end);
    const auto eq = line.find('=');
    if (eq != std::string_view::npos) pairs[std::string(line.substr(0, eq))] = std::string(line.substr(eq + 1));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return pairs;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto json = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!json.is_discarded()) check_round_trip(unfold::parse_job_options(json));
  check_round_trip(unfold::parse_job_options(key_value_lines(text)));
  return 0;
}
