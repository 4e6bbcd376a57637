// The Server-Sent Events reader `unfold submit` follows a job with.
#include "client/event_stream.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace unfold::cli {
namespace {

// Every event of `pieces`, fed one after another, as "name|data".
std::vector<std::string> events_of(const std::vector<std::string>& pieces) {
  EventStreamParser parser;
  std::vector<std::string> out;
  for (const std::string& piece : pieces)
    EXPECT_TRUE(parser.feed(piece, [&](const ServerEvent& e) {
      out.push_back(e.name + "|" + e.data);
      return true;
    }));
  return out;
}

TEST(EventStream, ReadsTheServersStatusEventsAndSkipsHeartbeats) {
  EXPECT_EQ(events_of({"event: status\ndata: {\"state\":\"running\"}\n\n: heartbeat\n\n",
                       "event: status\ndata: {\"state\":\"succeeded\"}\n\n"}),
            (std::vector<std::string>{"status|{\"state\":\"running\"}", "status|{\"state\":\"succeeded\"}"}));
}

TEST(EventStream, EventsSplitAnywhereAcrossPiecesReadTheSame) {
  const std::string stream = "event: status\r\ndata: a\r\n\r\ndata:b\ndata: c\n\nevent: x\rdata: d\r\r";
  const std::vector<std::string> whole = events_of({stream});
  EXPECT_EQ(whole, (std::vector<std::string>{"status|a", "message|b\nc", "x|d"}));
  for (std::size_t cut = 1; cut < stream.size(); ++cut)
    EXPECT_EQ(events_of({stream.substr(0, cut), stream.substr(cut)}), whole) << "cut at " << cut;
}

TEST(EventStream, AnEventWithoutDataOrAnEndIsNotDispatched) {
  EXPECT_TRUE(events_of({"event: status\n\n", "retry: 10\nid: 4\n\n"}).empty());
  EXPECT_TRUE(events_of({"event: status\ndata: half"}).empty());  // the stream ended mid-event
}

TEST(EventStream, AnEndlessLineStopsTheStream) {
  EventStreamParser parser;
  const std::string piece(64 * 1024, 'x');
  bool going = true;
  for (std::size_t fed = 0; going && fed <= 2 * EventStreamParser::kMaxLine; fed += piece.size())
    going = parser.feed(piece, [](const ServerEvent&) { return true; });
  EXPECT_FALSE(going);
}

TEST(EventStream, ACallbackReturningFalseStopsTheStream) {
  EventStreamParser parser;
  int seen = 0;
  EXPECT_FALSE(parser.feed("data: 1\n\ndata: 2\n\n", [&](const ServerEvent&) { return ++seen < 1; }));
  EXPECT_EQ(seen, 1);
}

}  // namespace
}  // namespace unfold::cli
