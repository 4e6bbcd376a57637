// `unfold submit` against a scripted in-test HTTP server: 503 + Retry-After and connection failures are
// retried within bounds, the API key is sent as a Bearer token, 401 is one clear line, and --json prints one
// parseable object per input with the documented fields.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "client/submit.h"

// Last: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace unfold::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using std::chrono::milliseconds;

constexpr const char* kResultBytes = "glTF-fake-result";

// A tiny stand-in for unfold-server whose misbehaviour the test scripts.
class FakeServer {
 public:
  int busy_posts = 0;           // answer this many POSTs with 503 + Retry-After: 1 first
  int busy_polls = 0;           // answer this many status GETs with 503 (no Retry-After) first
  int bad_gateway_results = 0;  // answer this many result GETs with 502 first
  std::string required_key;     // when set, a request without `Bearer required_key` gets 401
  // GET /v1/jobs/{id}/events: absent (404, as from a server or proxy without it), the running and the
  // succeeded status, or the running status only (a stream cut short)
  enum class Events { absent, full, cut } events = Events::absent;

  FakeServer() {
    server_.Post("/v1/jobs", [this](const httplib::Request& req, httplib::Response& res) { post(req, res); });
    server_.Get(R"(/v1/jobs/([0-9a-f]{32}))", [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      std::lock_guard lock(mutex_);
      if (busy_polls > 0) {
        --busy_polls;
        res.status = 503;
        return;
      }
      const int polls = ++polls_[req.matches[1].str()];
      json status = {{"id", req.matches[1].str()},
                     {"state", polls < 2 ? "running" : "succeeded"},
                     {"stage", polls < 2 ? "segment" : "metrics"},
                     {"progress", polls < 2 ? 0.4 : 1.0}};
      res.set_content(status.dump(), "application/json");
    });
    server_.Get(
        R"(/v1/jobs/([0-9a-f]{32})/events)", [this](const httplib::Request& req, httplib::Response& res) {
          if (!authorized(req, res)) return;
          if (events == Events::absent) {
            res.status = 404;
            return;
          }
          const std::string id = req.matches[1].str();
          std::string stream =
              ": heartbeat\n\nevent: status\ndata: " +
              json{{"id", id}, {"state", "running"}, {"stage", "pack"}, {"progress", 0.6}}.dump() + "\n\n";
          if (events == Events::full)
            stream +=
                "event: status\ndata: " + json{{"id", id}, {"state", "succeeded"}, {"progress", 1.0}}.dump() +
                "\n\n";
          res.set_content(stream, "text/event-stream");
        });
    server_.Get(R"(/v1/jobs/([0-9a-f]{32})/result)",
                [this](const httplib::Request& req, httplib::Response& res) {
                  if (!authorized(req, res)) return;
                  std::lock_guard lock(mutex_);
                  if (bad_gateway_results > 0) {
                    --bad_gateway_results;
                    res.status = 502;
                    return;
                  }
                  res.set_content(kResultBytes, "model/gltf-binary");
                });
    server_.Get(
        R"(/v1/jobs/([0-9a-f]{32})/metrics)", [this](const httplib::Request& req, httplib::Response& res) {
          if (!authorized(req, res)) return;
          json metrics = {{"version", 1}, {"summary", {{"charts", 4}, {"job", req.matches[1].str()}}}};
          res.set_content(metrics.dump(), "application/json");
        });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // The socket is bound and listening already; connections queue until the loop runs.
    while (!server_.is_running()) std::this_thread::sleep_for(milliseconds(1));
  }
  ~FakeServer() { stop(); }
  void stop() {
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int posts() {
    std::lock_guard lock(mutex_);
    return posts_;
  }
  int status_polls() {
    std::lock_guard lock(mutex_);
    int n = 0;
    for (const auto& [id, polls] : polls_) n += polls;
    return n;
  }
  std::vector<std::string> authorizations() {
    std::lock_guard lock(mutex_);
    return authorizations_;
  }
  std::vector<std::string> idempotency_keys() {
    std::lock_guard lock(mutex_);
    return idempotency_keys_;
  }

 private:
  bool authorized(const httplib::Request& req, httplib::Response& res) {
    std::lock_guard lock(mutex_);
    authorizations_.push_back(req.get_header_value("Authorization"));
    if (required_key.empty() || req.get_header_value("Authorization") == "Bearer " + required_key)
      return true;
    res.status = 401;
    res.set_content(R"({"error":{"code":"unauthorized","message":"missing or wrong API key"}})",
                    "application/json");
    return false;
  }

  void post(const httplib::Request& req, httplib::Response& res) {
    if (!authorized(req, res)) return;
    std::lock_guard lock(mutex_);
    ++posts_;
    idempotency_keys_.push_back(req.get_header_value("Idempotency-Key"));
    if (busy_posts > 0) {
      --busy_posts;
      res.status = 503;
      res.set_header("Retry-After", "1");
      res.set_content(R"({"error":{"code":"queue_full","message":"the queue is full"}})", "application/json");
      return;
    }
    char id[33];
    std::snprintf(id, sizeof id, "%032x", ++next_id_);
    res.status = 202;
    res.set_header("Location", std::string("/v1/jobs/") + id);
    res.set_content(json{{"id", id}, {"state", "queued"}, {"stage", ""}, {"progress", 0.0}}.dump(),
                    "application/json");
  }

  httplib::Server server_;
  std::thread thread_;
  int port_ = -1;
  std::mutex mutex_;
  int posts_ = 0;
  unsigned next_id_ = 0;
  std::map<std::string, int> polls_;
  std::vector<std::string> authorizations_;
  std::vector<std::string> idempotency_keys_;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class SubmitRetryTest : public testing::Test {
 protected:
  fs::path scratch_ = fs::temp_directory_path() / ("unfold_retry_" + std::to_string(::getpid()));
  std::vector<milliseconds> delays_;
  RetryPolicy policy_;
  Command command_;

  void SetUp() override {
    fs::create_directories(scratch_);
    std::ofstream(scratch_ / "in.glb") << "pretend mesh";
    policy_.sleep = [this](milliseconds d) { delays_.push_back(d); };
    command_.mode = Mode::submit;
    command_.inputs = {(scratch_ / "in.glb").string()};
  }
  void TearDown() override { fs::remove_all(scratch_); }

  FileJob file(std::string metrics = {}) {
    return FileJob{0, (scratch_ / "in.glb").string(), (scratch_ / "out.glb").string(), std::move(metrics)};
  }
};

TEST_F(SubmitRetryTest, BusyServerIsRetriedHonouringRetryAfter) {
  FakeServer server;
  server.busy_posts = 2;
  command_.server = server.url();
  policy_.retries = 5;
  std::vector<std::string> stages;
  const auto outcome = submit_file(file((scratch_ / "m.json").string()), command_, policy_,
                                   [&](std::string_view stage, double) { stages.emplace_back(stage); });
  ASSERT_TRUE(outcome.succeeded()) << outcome.error_message;
  EXPECT_EQ(server.posts(), 3);
  EXPECT_EQ(delays_, (std::vector<milliseconds>{milliseconds(1000), milliseconds(1000)}));
  // The same Idempotency-Key on every attempt, so a server that honours it never runs the job twice.
  const auto keys = server.idempotency_keys();
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0].size(), 32u);
  EXPECT_EQ(keys[0], keys[1]);
  EXPECT_EQ(keys[1], keys[2]);
  EXPECT_EQ(slurp(scratch_ / "out.glb"), kResultBytes);
  EXPECT_EQ(json::parse(slurp(scratch_ / "m.json")).at("summary").at("charts"), 4);
  EXPECT_EQ(outcome.summary.at("charts"), 4);
  EXPECT_EQ(outcome.job_id.size(), 32u);
  EXPECT_EQ(stages, std::vector<std::string>{"segment"});
}

TEST_F(SubmitRetryTest, TheEventStreamTellsTheEndWithoutPolling) {
  FakeServer server;
  server.events = FakeServer::Events::full;
  command_.server = server.url();
  std::vector<std::string> stages;
  const auto outcome = submit_file(file(), command_, policy_,
                                   [&](std::string_view stage, double) { stages.emplace_back(stage); });
  ASSERT_TRUE(outcome.succeeded()) << outcome.error_message;
  EXPECT_EQ(server.status_polls(), 0);
  EXPECT_TRUE(delays_.empty());
  EXPECT_EQ(stages, std::vector<std::string>{"pack"});
  EXPECT_EQ(slurp(scratch_ / "out.glb"), kResultBytes);
}

TEST_F(SubmitRetryTest, AStreamCutShortFallsBackToPolling) {
  FakeServer server;
  server.events = FakeServer::Events::cut;
  command_.server = server.url();
  std::vector<std::string> stages;
  const auto outcome = submit_file(file(), command_, policy_,
                                   [&](std::string_view stage, double) { stages.emplace_back(stage); });
  ASSERT_TRUE(outcome.succeeded()) << outcome.error_message;
  EXPECT_EQ(server.status_polls(), 2);  // running, then succeeded
  EXPECT_EQ(stages, (std::vector<std::string>{"pack", "segment"}));
  EXPECT_EQ(slurp(scratch_ / "out.glb"), kResultBytes);
}

TEST_F(SubmitRetryTest, GivesUpAfterTheRetriesWithOneLine) {
  FakeServer server;
  server.busy_posts = 1000;
  command_.server = server.url();
  policy_.retries = 3;
  const auto outcome = submit_file(file(), command_, policy_, nullptr);
  EXPECT_FALSE(outcome.succeeded());
  EXPECT_EQ(outcome.state, "failed");
  EXPECT_EQ(outcome.error_code, "queue_full");
  EXPECT_NE(outcome.error_message.find("503"), std::string::npos) << outcome.error_message;
  EXPECT_NE(outcome.error_message.find("after 3 retries"), std::string::npos) << outcome.error_message;
  EXPECT_EQ(outcome.error_message.find('\n'), std::string::npos);
  EXPECT_EQ(server.posts(), 4);
  EXPECT_EQ(delays_.size(), 3u);
  EXPECT_FALSE(fs::exists(scratch_ / "out.glb"));
}

TEST_F(SubmitRetryTest, NoRetriesMeansOneAttempt) {
  FakeServer server;
  server.busy_posts = 1;
  command_.server = server.url();
  policy_.retries = 0;
  const auto outcome = submit_file(file(), command_, policy_, nullptr);
  EXPECT_EQ(outcome.error_code, "queue_full");
  EXPECT_EQ(server.posts(), 1);
  EXPECT_TRUE(delays_.empty());
}

TEST_F(SubmitRetryTest, PollAndDownloadAreRetriedToo) {
  FakeServer server;
  server.busy_polls = 1;
  server.bad_gateway_results = 1;
  command_.server = server.url();
  const auto outcome = submit_file(file(), command_, policy_, nullptr);
  ASSERT_TRUE(outcome.succeeded()) << outcome.error_message;
  ASSERT_EQ(delays_.size(), 2u);
  // Neither answer had a Retry-After: the first backoff step, with at most a quarter of jitter.
  for (milliseconds d : delays_) {
    EXPECT_GE(d, policy_.first_delay);
    EXPECT_LE(d, policy_.first_delay + policy_.first_delay / 4);
  }
  EXPECT_EQ(slurp(scratch_ / "out.glb"), kResultBytes);
}

TEST_F(SubmitRetryTest, ConnectionFailuresAreRetriedThenReported) {
  std::string url;
  {
    FakeServer gone;
    url = gone.url();
  }  // nothing listens on that port any more
  command_.server = url;
  policy_.retries = 2;
  const auto outcome = submit_file(file(), command_, policy_, nullptr);
  EXPECT_EQ(outcome.error_code, "unreachable");
  EXPECT_NE(outcome.error_message.find("cannot reach the server"), std::string::npos)
      << outcome.error_message;
  EXPECT_NE(outcome.error_message.find("after 2 retries"), std::string::npos) << outcome.error_message;
  EXPECT_EQ(delays_.size(), 2u);
}

TEST_F(SubmitRetryTest, ApiKeyIsSentAsBearerOnEveryRequest) {
  FakeServer server;
  server.required_key = "k-123";
  command_.server = server.url();
  command_.api_key = "k-123";
  command_.json = true;  // also fetches the metrics
  const auto outcome = submit_file(file(), command_, policy_, nullptr);
  ASSERT_TRUE(outcome.succeeded()) << outcome.error_message;
  const auto seen = server.authorizations();
  ASSERT_GE(seen.size(), 5u);  // post, events, polls, result, metrics
  for (const auto& header : seen) EXPECT_EQ(header, "Bearer k-123");
}

TEST_F(SubmitRetryTest, MissingOrWrongKeyIsOneClearLineAndNotRetried) {
  FakeServer server;
  server.required_key = "right";
  command_.server = server.url();
  for (const std::string key : {"", "wrong"}) {
    command_.api_key = key;
    const auto outcome = submit_file(file(), command_, policy_, nullptr);
    EXPECT_EQ(outcome.error_code, "unauthorized") << key;
    EXPECT_NE(outcome.error_message.find("HTTP 401"), std::string::npos) << outcome.error_message;
    EXPECT_NE(outcome.error_message.find("--api-key"), std::string::npos) << outcome.error_message;
    EXPECT_EQ(outcome.error_message.find('\n'), std::string::npos);
  }
  EXPECT_EQ(server.authorizations(), (std::vector<std::string>{"", "Bearer wrong"}));
  EXPECT_TRUE(delays_.empty());
}

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `ENV unfold ARGS` through the shell, capturing stdout and stderr.
CliRun run_cli(const std::string& env, const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string command =
      env + " '" + UNFOLD_CLI + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

TEST_F(SubmitRetryTest, JsonBatchThroughTheBinary) {
  FakeServer server;
  server.busy_posts = 1;  // one file waits a second
  server.required_key = "env-key";
  std::ofstream(scratch_ / "b.glb") << "another";
  const fs::path missing = scratch_ / "missing.glb";
  const fs::path out_dir = scratch_ / "results";
  const std::string args = "submit '" + (scratch_ / "in.glb").string() + "' '" +
                           (scratch_ / "b.glb").string() + "' '" + missing.string() + "' -o '" +
                           out_dir.string() + "' --metrics-dir '" + (scratch_ / "m").string() +
                           "' --jobs 2 --json --quiet --server " + server.url();
  const CliRun run = run_cli("UNFOLD_API_KEY=env-key", args, scratch_);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  // One stderr line, naming the missing file.
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("unfold: " + missing.string() + ": "), std::string::npos) << run.err;

  const auto lines = json_lines(run.out);
  ASSERT_EQ(lines.size(), 3u) << run.out;
  std::map<std::string, json> by_input;
  for (const json& line : lines) by_input[line.at("input").get<std::string>()] = line;
  for (const std::string stem : {"in", "b"}) {
    const json& line = by_input.at((scratch_ / (stem + ".glb")).string());
    EXPECT_EQ(line.at("state"), "succeeded") << line;
    EXPECT_EQ(line.at("output"), (out_dir / (stem + ".glb")).string());
    EXPECT_EQ(line.at("metrics"), (scratch_ / "m" / (stem + ".metrics.json")).string());
    EXPECT_EQ(line.at("job").get<std::string>().size(), 32u);
    EXPECT_EQ(line.at("summary").at("charts"), 4);
    EXPECT_EQ(line.at("summary").at("job"), line.at("job"));
    EXPECT_FALSE(line.contains("error"));
    EXPECT_EQ(slurp(out_dir / (stem + ".glb")), kResultBytes);
  }
  const json& failed = by_input.at(missing.string());
  EXPECT_EQ(failed.at("state"), "failed");
  EXPECT_TRUE(failed.at("job").is_null());
  EXPECT_FALSE(failed.at("error").at("message").get<std::string>().empty());
  EXPECT_FALSE(failed.contains("summary"));
  EXPECT_EQ(server.posts(), 3);  // two files, one of them retried once
}

}  // namespace
}  // namespace unfold::cli
