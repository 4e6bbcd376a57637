// The parts behind the issue 6 routes, without HTTP: the event broadcaster, callback URL validation and
// signatures (against RFC 4231's HMAC-SHA256 vectors), and the new flags.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "server/callback_sender.h"
#include "server/config.h"
#include "server/job_events.h"
// httplib last: its <resolv.h> breaks other headers.
#include <httplib.h>

namespace unfold::server {
namespace {

using std::chrono::milliseconds;

TEST(JobEvents, WaitReturnsOnPublishAndTimesOutOtherwise) {
  JobEvents events;
  const std::uint64_t seen = events.sequence();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(events.wait(seen, milliseconds(30)), seen);
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(25));
  std::thread publisher([&] {
    std::this_thread::sleep_for(milliseconds(20));
    events.publish(JobStatus{});
  });
  EXPECT_EQ(events.wait(seen, std::chrono::seconds(20)), seen + 1);
  publisher.join();
  // A change published before the wait starts is not missed.
  events.publish(JobStatus{});
  EXPECT_EQ(events.wait(seen + 1, std::chrono::seconds(20)), seen + 2);
}

TEST(JobEvents, CloseWakesEveryWaiterForGood) {
  JobEvents events;
  std::thread waiter([&] { events.wait(events.sequence(), std::chrono::seconds(20)); });
  std::this_thread::sleep_for(milliseconds(20));
  events.close();
  waiter.join();
  EXPECT_TRUE(events.closed());
  const auto start = std::chrono::steady_clock::now();
  events.wait(events.sequence(), std::chrono::seconds(20));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(CallbackUrl, AcceptsHttpAndHttpsOnly) {
  for (const char* good : {"http://127.0.0.1:8080/hook", "https://example.com", "HTTPS://Example.com/a?b=c#d",
                           "http://[::1]:9000/x", "http://host.example:1/"})
    EXPECT_TRUE(check_callback_url(good)) << good;
  for (const char* bad :
       {"", "ftp://example.com/", "example.com/hook", "http://", "https:///path", "http://:80/",
        "http://a b/", "http://host:0/", "http://host:65536/", "http://host:8x/", "http://user:pw@host/",
        "http://[::1/", "javascript:alert(1)", "http://h\x01/"}) {
    const auto checked = check_callback_url(bad);
    ASSERT_FALSE(checked) << bad;
    EXPECT_EQ(checked.error().code, Errc::invalid_argument);
    EXPECT_EQ(checked.error().pointer, "/callback_url");
  }
  EXPECT_FALSE(check_callback_url("http://h/" + std::string(2048, 'a')));
}

TEST(CallbackSignature, MatchesRfc4231Vectors) {
  // RFC 4231 test case 2 and test case 1 (key 20 x 0x0b).
  EXPECT_EQ(callback_signature("Jefe", "what do ya want for nothing?"),
            "sha256=5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  EXPECT_EQ(callback_signature(std::string(20, '\x0b'), "Hi There"),
            "sha256=b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  EXPECT_NE(callback_signature("Jefe", "what do ya want for nothing!"),
            callback_signature("Jefe", "what do ya want for nothing?"));
}

TEST(CallbackSender, GivesUpOnAnUnreachableUrlAndStopsPromptly) {
  CallbackOptions options;
  options.attempts = 2;
  options.first_backoff = milliseconds(10);
  options.timeout = milliseconds(500);
  CallbackSender sender(options);
  sender.send("http://127.0.0.1:9/nothing-listens", "0123456789abcdef0123456789abcdef", "{}");
  for (int i = 0; i < 500 && sender.abandoned() == 0; ++i) std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(sender.abandoned(), 1);
  EXPECT_EQ(sender.delivered(), 0);
  const auto start = std::chrono::steady_clock::now();
  sender.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  sender.send("http://127.0.0.1:9/", "x", "{}");  // ignored once stopped
}

TEST(CallbackSender, DropsDeliveriesBeyondItsPendingLimit) {
  httplib::Server slow;
  std::atomic<int> arrived{0}, received{0};
  slow.Post("/slow", [&](const httplib::Request&, httplib::Response& res) {
    ++arrived;
    std::this_thread::sleep_for(milliseconds(300));
    ++received;
    res.status = 204;
  });
  const int port = slow.bind_to_any_port("127.0.0.1");
  std::thread listener([&] { slow.listen_after_bind(); });
  while (!slow.is_running()) std::this_thread::sleep_for(milliseconds(5));
  CallbackOptions options;
  options.max_pending = 1;
  CallbackSender sender(options);
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/slow";
  sender.send(url, "a", "{}");
  // Once the first request has arrived, the thread is busy with it and nothing waits.
  for (int i = 0; i < 2000 && arrived == 0; ++i) std::this_thread::sleep_for(milliseconds(5));
  ASSERT_EQ(arrived.load(), 1);
  sender.send(url, "b", "{}");  // waits
  sender.send(url, "c", "{}");  // over the limit: dropped at once
  EXPECT_EQ(sender.abandoned(), 1);
  for (int i = 0; i < 500 && sender.delivered() < 2; ++i) std::this_thread::sleep_for(milliseconds(10));
  EXPECT_EQ(sender.delivered(), 2);
  EXPECT_EQ(received.load(), 2);
  sender.stop();
  slow.stop();
  listener.join();
}

TEST(StreamFlags, ParseWithDefaultsRangesAndEnvironment) {
  auto defaults = parse_command_line({});
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->config.callback_secret, "");
  EXPECT_EQ(defaults->config.sync_max_triangles, 200'000u);
  EXPECT_EQ(defaults->config.events_heartbeat_s, 5);

  const std::vector<std::string_view> args = {"--callback-secret", "abc", "--sync-max-triangles", "1000",
                                              "--events-heartbeat-s=2"};
  auto parsed = parse_command_line(args);
  ASSERT_TRUE(parsed) << parsed.error().message;
  EXPECT_EQ(parsed->config.callback_secret, "abc");
  EXPECT_EQ(parsed->config.sync_max_triangles, 1000u);
  EXPECT_EQ(parsed->config.events_heartbeat_s, 2);

  for (const std::vector<std::string_view>& bad : {std::vector<std::string_view>{"--sync-max-triangles", "0"},
                                                   {"--events-heartbeat-s", "0"},
                                                   {"--events-heartbeat-s", "x"},
                                                   {"--callback-secret", ""}})
    EXPECT_FALSE(parse_command_line(bad)) << bad[0] << " " << bad[1];

  const Environment env = [](std::string_view name) -> std::optional<std::string> {
    if (name == "UNFOLD_CALLBACK_SECRET") return "from-env";
    if (name == "UNFOLD_SYNC_MAX_TRIANGLES") return "77";
    return std::nullopt;
  };
  auto from_env = parse_command_line({}, env);
  ASSERT_TRUE(from_env) << from_env.error().message;
  EXPECT_EQ(from_env->config.callback_secret, "from-env");
  EXPECT_EQ(from_env->config.sync_max_triangles, 77u);
  const std::vector<std::string_view> override_args = {"--callback-secret", "flag"};
  EXPECT_EQ(parse_command_line(override_args, env)->config.callback_secret, "flag");
  for (const char* flag : {"--callback-secret", "--sync-max-triangles", "--events-heartbeat-s"})
    EXPECT_NE(usage().find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace unfold::server
