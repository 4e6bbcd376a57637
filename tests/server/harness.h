#pragma once
//! Helpers shared by the server tests: a temporary data directory, a controllable fake job runner, an
//! in-process server on an ephemeral port, and polling.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

// The server headers (and Eigen, through the pipeline) come before httplib.h: it pulls in <resolv.h>, whose
// `_res` macro breaks Eigen's headers.
// clang-format off
#include "server/job_store.h"
#include "server/server.h"
#include <httplib.h>
#include <nlohmann/json.hpp>
// clang-format on

namespace unfold::server::test {

//! A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() : path_(std::filesystem::temp_directory_path() / ("unfold-server-test-" + new_job_id())) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

//! A job runner whose behaviour the test controls: it reports progress, optionally waits for release()
//! (polling the cancel flag), then succeeds with fixed bytes, fails, or throws.
class FakeRunner {
 public:
  enum class Outcome { succeed, fail_unprocessable, throw_exception };

  std::string output = std::string("glTF\x02\x00\x00\x00", 8) + "fake-output";
  nlohmann::json metrics = {{"fake", true}};
  Outcome outcome = Outcome::succeed;
  bool block = false;  //!< wait in "segment" until release() or cancel

  void release() {
    std::lock_guard lock(mutex_);
    released_ = true;
    wake_.notify_all();
  }
  int calls() const { return calls_.load(); }

  JobRunner runner() {
    return [this](const JobRequest& request, RunContext& run) -> Result<JobResult> {
      ++calls_;
      last_input_size_ = request.input.size();
      run.progress("import", 1.0);
      run.progress("topology", 0.9);  // a sub-stage the status must not show
      run.progress("segment", 0.5);
      while (block) {
        UNFOLD_RETURN_IF_ERROR(run.check());
        std::unique_lock lock(mutex_);
        if (wake_.wait_for(lock, std::chrono::milliseconds(5), [this] { return released_; })) break;
      }
      UNFOLD_RETURN_IF_ERROR(run.check());
      if (outcome == Outcome::fail_unprocessable) return fail(Errc::unprocessable, "fake: no triangles");
      if (outcome == Outcome::throw_exception) throw std::runtime_error("fake runner exploded");
      JobResult result;
      result.output.assign(output.begin(), output.end());
      result.metrics = metrics;
      return result;
    };
  }

  std::size_t last_input_size() const { return last_input_size_.load(); }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool released_ = false;
  std::atomic<int> calls_{0};
  std::atomic<std::size_t> last_input_size_{0};
};

//! unfold::server::Server on 127.0.0.1:<ephemeral>, serving from a thread for the object's lifetime.
class InProcessServer {
 public:
  InProcessServer(ServerConfig config, JobRunner runner) {
    config.host = "127.0.0.1";
    config.port = 0;
    config.log_requests = false;  // keep the test output readable
    auto server = Server::create(config, std::move(runner));
    if (!server) throw std::runtime_error(server.error().message);
    server_ = std::move(*server);
    auto port = server_->bind();
    if (!port) throw std::runtime_error(port.error().message);
    port_ = *port;
    thread_ = std::thread([this] { server_->run(); });
    // Answered only once the accept loop runs, after which stop() is sure to end it.
    for (int attempt = 0; attempt < 500 && !client().Get("/healthz"); ++attempt)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~InProcessServer() {
    server_->stop();
    thread_.join();
    server_->shutdown();
  }

  int port() const { return port_; }
  httplib::Client client() const {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(std::chrono::seconds(30));
    return client;
  }

 private:
  std::unique_ptr<Server> server_;
  int port_ = 0;
  std::thread thread_;
};

//! Polls `condition` every 10 ms for up to `limit`; true once it holds.
inline bool eventually(const std::function<bool()>& condition,
                       std::chrono::milliseconds limit = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return condition();
}

//! The body as JSON, or a discarded value when it is not JSON.
inline nlohmann::json body_json(const httplib::Result& res) {
  if (!res) return nlohmann::json(nlohmann::json::value_t::discarded);
  return nlohmann::json::parse(res->body, nullptr, /*allow_exceptions=*/false);
}

//! A minimal GLB header (version 2, total length 12 + payload), enough for the server's sniffing.
inline std::string fake_glb(std::size_t payload = 20) {
  const std::uint32_t length = static_cast<std::uint32_t>(12 + payload);
  std::string bytes = "glTF";
  for (std::uint32_t value : {2u, length})
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
  bytes.append(payload, ' ');
  return bytes;
}

}  // namespace unfold::server::test
