// A bounded load test of the real unfold-server binary: 64 concurrent clients for 60 s (UNFOLD_LOAD_SECONDS
// overrides) submit small glTF jobs and poll each to completion, retrying the server's deliberate 503s. It
// asserts no other errors, that every accepted job succeeds, and that the server's resident memory after the
// run stays within a margin of what it was after a warm-up. Only 127.0.0.1 is contacted.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "support/server_process.h"
#include "tiny_gltf.h"
// httplib last: its <resolv.h> breaks other headers.
#include <httplib.h>

namespace unfold::server::test {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kClients = 64;
constexpr std::int64_t kRssMarginKib = 96 * 1024;  //!< allowed growth after the warm-up: 96 MiB
constexpr auto kPollInterval = std::chrono::milliseconds(40);
constexpr auto kJobLimit = std::chrono::seconds(60);  //!< one accepted job must finish within this

int load_seconds() {
  const char* text = std::getenv("UNFOLD_LOAD_SECONDS");
  const int value = text ? std::atoi(text) : 60;
  return value > 0 ? value : 60;
}

//! The pid of the process whose command line names `needle` (the test's own data directory), or -1.
int find_pid(const std::string& needle) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline", std::ios::binary);
    const std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(needle) != std::string::npos && cmdline.find("unfold-server") != std::string::npos)
      return std::stoi(name);
  }
  return -1;
}

//! VmRSS of /proc/<pid>/status in KiB, or -1.
std::int64_t rss_kib(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6);
  return -1;
}

struct Tally {
  std::atomic<long> accepted{0}, succeeded{0}, failed_jobs{0}, retried_503{0}, errors{0};
  std::mutex mutex;
  std::vector<std::string> first_errors;  //!< the first few, for the failure message
  void error(const std::string& what) {
    ++errors;
    std::lock_guard lock(mutex);
    if (first_errors.size() < 10) first_errors.push_back(what);
  }
};

//! Polls one job until it has finished; its final state, or "" on an error (recorded).
std::string wait_for_job(httplib::Client& client, const std::string& id, Tally& tally) {
  const auto deadline = Clock::now() + kJobLimit;
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(kPollInterval);
    auto res = client.Get(("/v1/jobs/" + id).c_str());
    if (!res) {
      tally.error("GET status: " + httplib::to_string(res.error()));
      return "";
    }
    if (res->status != 200) {
      tally.error("GET status " + std::to_string(res->status) + ": " + res->body);
      return "";
    }
    const json status = json::parse(res->body, nullptr, false);
    const std::string state = status.is_object() ? status.value("state", "") : "";
    if (state == "succeeded" || state == "failed" || state == "cancelled") {
      if (state != "succeeded") tally.error("job " + id + " ended " + res->body);
      return state;
    }
  }
  tally.error("job " + id + " did not finish in time");
  return "";
}

//! One client: submit, poll to the end, repeat until `stop`; 503 answers are waited out and retried.
void client_loop(int port, int index, Clock::time_point stop, Tally& tally) {
  httplib::Client client("127.0.0.1", port);
  client.set_keep_alive(true);
  client.set_connection_timeout(std::chrono::seconds(10));
  client.set_read_timeout(std::chrono::seconds(30));
  std::mt19937 jitter(static_cast<unsigned>(index));  // seeded: the run is reproducible in its requests
  long sequence = 0;
  while (Clock::now() < stop) {
    const std::string body = tiny_gltf(3, static_cast<long long>(index) * 1'000'000 + sequence++);
    const auto sent = Clock::now();
    auto res = client.Post("/v1/jobs?resolution=128", body, "model/gltf+json");
    if (!res) {
      tally.error("POST: " + httplib::to_string(res.error()) + " after " +
                  std::to_string(std::chrono::duration<double>(Clock::now() - sent).count()) + " s");
      continue;
    }
    if (res->status == 503) {
      ++tally.retried_503;
      std::this_thread::sleep_for(std::chrono::milliseconds(100 + jitter() % 200));
      continue;
    }
    if (res->status != 202) {
      tally.error("POST " + std::to_string(res->status) + ": " + res->body);
      continue;
    }
    ++tally.accepted;
    const json status = json::parse(res->body, nullptr, false);
    const std::string id = status.is_object() ? status.value("id", "") : "";
    const std::string state = wait_for_job(client, id, tally);
    if (state == "succeeded")
      ++tally.succeeded;
    else if (!state.empty())
      ++tally.failed_jobs;
  }
}

TEST(ServerLoad, SixtyFourClientsForAMinute) {
  // tmpfs when there is one: tens of thousands of small job folders are slow to write and delete on disk.
  const std::filesystem::path base =
      std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
  const std::filesystem::path dir = base / ("unfold-load-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    // A small queue, so that the deliberate 503 path (queue_full, with Retry-After) is exercised too.
    testing_support::LocalServer server(
        UNFOLD_SERVER_BINARY, dir.string(),
        {"--workers", "2", "--queue-size", "16", "--max-uploads", "64", "--quiet"});
    ASSERT_TRUE(server.started());
    const int pid = find_pid(dir.string());
    ASSERT_GT(pid, 0) << "cannot find the server process";

    const int seconds = load_seconds();
    const auto warmup = std::chrono::seconds(std::max(2, seconds / 6));
    const auto start = Clock::now();
    const auto stop = start + std::chrono::seconds(seconds);
    Tally tally;
    std::vector<std::thread> clients;
    for (int i = 0; i < kClients; ++i)
      clients.emplace_back(client_loop, server.port(), i, stop, std::ref(tally));

    std::this_thread::sleep_for(warmup);
    const std::int64_t rss_start = rss_kib(pid);
    const long succeeded_at_warmup = tally.succeeded.load();
    for (std::thread& client : clients) client.join();
    const auto elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const auto measured = std::chrono::duration<double>(Clock::now() - start - warmup).count();
    const std::int64_t rss_end = rss_kib(pid);

    std::printf(
        "load: %d clients, %.1f s: %ld jobs accepted, %ld succeeded, %ld failed, %ld errors, "
        "%ld deliberate 503s retried\n",
        kClients, elapsed, tally.accepted.load(), tally.succeeded.load(), tally.failed_jobs.load(),
        tally.errors.load(), tally.retried_503.load());
    std::printf("load: %.1f jobs/s overall, %.1f jobs/s after the warm-up\n", tally.succeeded / elapsed,
                (tally.succeeded - succeeded_at_warmup) / measured);
    std::printf(
        "load: server VmRSS %lld KiB after %lld s warm-up, %lld KiB at the end (%+lld KiB; margin %lld)\n",
        static_cast<long long>(rss_start), static_cast<long long>(warmup.count()),
        static_cast<long long>(rss_end), static_cast<long long>(rss_end - rss_start),
        static_cast<long long>(kRssMarginKib));

    EXPECT_EQ(tally.errors.load(), 0) << ::testing::PrintToString(tally.first_errors);
    EXPECT_GT(tally.accepted.load(), kClients) << "the load test did not get going";
    EXPECT_EQ(tally.succeeded.load(), tally.accepted.load()) << "every accepted job succeeds";
    ASSERT_GT(rss_start, 0);
    ASSERT_GT(rss_end, 0);
    EXPECT_LE(rss_end, rss_start + kRssMarginKib);
    const auto stopping = Clock::now();
    EXPECT_EQ(server.process().stop(), 0) << "SIGTERM after the load stops the server cleanly";
    std::printf("load: the server stopped in %.1f s\n",
                std::chrono::duration<double>(Clock::now() - stopping).count());
  }
  const auto cleaning = Clock::now();
  std::filesystem::remove_all(dir);
  std::printf("load: data dir removed in %.1f s\n",
              std::chrono::duration<double>(Clock::now() - cleaning).count());
}

}  // namespace
}  // namespace unfold::server::test
