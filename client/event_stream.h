#pragma once
//! Server-Sent Events read from a byte stream that arrives in pieces: the part of the WHATWG event-stream
//! format unfold-server's GET /v1/jobs/{id}/events uses (`event:` and `data:` fields, `:` comments, events
//! ended by a blank line; lines end with LF, CRLF or CR). Other fields are ignored, as the format says.

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace unfold::cli {

struct ServerEvent {
  std::string name = "message";  //!< the `event:` field, "message" when absent
  std::string data;              //!< the `data:` lines, joined by LF
};

class EventStreamParser {
 public:
  //! Called once per complete event; returning false stops the stream.
  using EventFn = std::function<bool(const ServerEvent&)>;

  //! A line longer than this ends the stream (no status is near it: a server gone wrong).
  static constexpr std::size_t kMaxLine = 1 << 20;

  //! Reads `bytes`, calling `on_event` for each event they complete. False once `on_event` returned false
  //! or a line passed kMaxLine (the rest of `bytes` is left unread).
  bool feed(std::string_view bytes, const EventFn& on_event);

 private:
  bool end_line(const EventFn& on_event);  //!< a line is complete: a field, or the end of an event

  std::string line_;
  bool after_cr_ = false;  //!< the last byte was CR: an LF right after it ends nothing more
  ServerEvent event_;
  bool has_data_ = false;
};

}  // namespace unfold::cli
