#include "client/event_stream.h"

#include <utility>

namespace unfold::cli {

bool EventStreamParser::feed(std::string_view bytes, const EventFn& on_event) {
  for (char c : bytes) {
    if (c == '\n' && after_cr_) {  // the LF of a CRLF
      after_cr_ = false;
      continue;
    }
    after_cr_ = c == '\r';
    if (c == '\r' || c == '\n') {
      if (!end_line(on_event)) return false;
    } else if (line_.size() < kMaxLine) {
      line_.push_back(c);
    } else {
      return false;
    }
  }
  return true;
}

bool EventStreamParser::end_line(const EventFn& on_event) {
  std::string line = std::exchange(line_, {});
  if (line.empty()) {  // dispatch; an event without data is dropped, as the format says
    ServerEvent event = std::exchange(event_, {});
    const bool had_data = std::exchange(has_data_, false);
    return !had_data || on_event(event);
  }
  if (line.front() == ':') return true;  // a comment (the server's heartbeat)
  const std::size_t colon = line.find(':');
  const std::string field = line.substr(0, colon);
  std::string value = colon == std::string::npos ? std::string() : line.substr(colon + 1);
  if (!value.empty() && value.front() == ' ') value.erase(0, 1);
  if (field == "event") {
    event_.name = value.empty() ? "message" : std::move(value);
  } else if (field == "data") {
    if (has_data_) event_.data.push_back('\n');
    event_.data += value;
    has_data_ = true;
  }
  return true;
}

}  // namespace unfold::cli
