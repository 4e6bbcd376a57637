// The real unfold-server binary under the conditions a build farm brings: kill -9 mid-job and a restart on
// the same data directory, cancellation of a running job (its latency is printed, not asserted), the
// environment as configuration, an unreachable --redis, and HTTPS with a self-signed certificate.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "harness.h"
#include "support/corpus.h"
#include "support/server_process.h"

namespace unfold::server::test {
namespace {

using nlohmann::json;
using testing_support::ServerProcess;

constexpr const char* kSlow = "synthetic/indices_u32.glb";

class DurabilityTest : public ::testing::Test {
 protected:
  void start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--host",     "127.0.0.1",          "--port", "0",
                                     "--data-dir", dir_.path().string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    process_ = std::make_unique<ServerProcess>(UNFOLD_SERVER_BINARY, args);
    port_ = process_->wait_for_port();
    ASSERT_GT(port_, 0);
  }
  void TearDown() override {
    if (process_) {
      EXPECT_EQ(process_->stop(), 0);
    }
  }
  httplib::Client client() {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(std::chrono::seconds(60));
    return client;
  }
  std::string submit(const std::string& rel, const std::string& query = "") {
    const auto bytes = corpus::read(rel);
    auto res = client().Post(("/v1/jobs" + query).c_str(), std::string(bytes.begin(), bytes.end()),
                             "model/gltf-binary");
    if (!res || res->status != 202) {
      ADD_FAILURE() << "POST failed: " << (res ? res->body : "no response");
      return "";
    }
    return body_json(res).value("id", "");
  }
  std::string state_of(const std::string& id) {
    return body_json(client().Get(("/v1/jobs/" + id).c_str())).value("state", "");
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> process_;
  int port_ = -1;
};

TEST_F(DurabilityTest, KillNineMidJobThenRestartCompletesItAndServesTheResult) {
  UNFOLD_REQUIRE_CORPUS_FILE(kSlow);
  start({"--workers", "1"});
  const std::string id = submit(kSlow);
  ASSERT_TRUE(eventually([&] { return state_of(id) == "running"; }));
  const std::string queued = submit(kSlow, "?padding=3");  // accepted, still waiting
  EXPECT_EQ(process_->stop(SIGKILL), 128 + SIGKILL);
  process_.reset();

  start({"--workers", "1"});
  for (const std::string& job : {id, queued}) {
    ASSERT_TRUE(eventually(
        [&] {
          const std::string state = state_of(job);
          return state == "succeeded" || state == "failed" || state == "cancelled";
        },
        std::chrono::seconds(180)));
    EXPECT_EQ(state_of(job), "succeeded") << job;
    auto result = client().Get(("/v1/jobs/" + job + "/result").c_str());
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 200);
    EXPECT_EQ(result->body.substr(0, 4), "glTF");
  }
  // Restarted once more, the finished jobs are served from disk as they are.
  EXPECT_EQ(process_->stop(), 0);
  start({"--workers", "1"});
  EXPECT_EQ(state_of(id), "succeeded");
  EXPECT_EQ(client().Get(("/v1/jobs/" + id + "/metrics").c_str())->status, 200);
}

TEST_F(DurabilityTest, CancellingARunningJobLandsAndItsLatencyIsReported) {
  UNFOLD_REQUIRE_CORPUS_FILE(kSlow);
  start({"--workers", "1"});
  std::vector<std::pair<std::string, double>> latencies_ms;  // stage at the DELETE, milliseconds
  for (int i = 0; i < 3; ++i) {
    const std::string id = submit(kSlow, "?padding=" + std::to_string(4 + i));
    ASSERT_TRUE(eventually([&] { return state_of(id) == "running"; }));
    std::this_thread::sleep_for(std::chrono::milliseconds(150 * i));  // a few different stages
    const auto asked = std::chrono::steady_clock::now();
    auto res = client().Delete(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
    const std::string stage = body_json(res).value("stage", "");
    std::string state;
    ASSERT_TRUE(eventually(
        [&] {
          state = state_of(id);
          return state != "running";
        },
        std::chrono::seconds(60)));
    latencies_ms.emplace_back(
        stage, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - asked).count());
    EXPECT_TRUE(state == "cancelled" || state == "succeeded") << state;
  }
  for (const auto& [stage, ms] : latencies_ms)
    std::cout << "[ latency  ] DELETE (during " << stage << ") to cancelled: " << ms << " ms\n";
}

TEST_F(DurabilityTest, EnvironmentConfiguresAndFlagsWin) {
  UNFOLD_REQUIRE_CORPUS_FILE(kSlow);
  setenv("UNFOLD_MAX_BODY_MB", "1", 1);
  start();
  unsetenv("UNFOLD_MAX_BODY_MB");
  const auto bytes = corpus::read(kSlow);
  auto res = client().Post("/v1/jobs", std::string(bytes.begin(), bytes.end()), "model/gltf-binary");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(process_->stop(), 0);

  setenv("UNFOLD_MAX_BODY_MB", "1", 1);
  start({"--max-body-mb", "64"});
  unsetenv("UNFOLD_MAX_BODY_MB");
  EXPECT_FALSE(submit(kSlow).empty());
}

TEST_F(DurabilityTest, SigtermWithGraceLetsTheRunningJobFinish) {
  UNFOLD_REQUIRE_CORPUS_FILE(kSlow);
  start({"--workers", "1", "--shutdown-grace-s", "120"});
  const std::string id = submit(kSlow);
  ASSERT_TRUE(eventually([&] { return state_of(id) == "running"; }));
  EXPECT_EQ(process_->stop(SIGTERM), 0);
  process_.reset();
  std::ifstream in(dir_.path() / id / "status.json");
  EXPECT_EQ(json::parse(in, nullptr, false).value("state", ""), "succeeded");
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / id / "result.glb"));
}

TEST_F(DurabilityTest, DracoOverTheTriangleLimitFailsTheJobWithTooLarge) {
  const std::string drc = "draco/bunny_gltf.drc";
  UNFOLD_REQUIRE_CORPUS_FILE(drc);
  start({"--max-triangles", "10"});
  const std::string id = submit(drc);
  ASSERT_TRUE(eventually([&] {
    const std::string state = state_of(id);
    return state == "failed" || state == "succeeded";
  }));
  const json status = body_json(client().Get(("/v1/jobs/" + id).c_str()));
  EXPECT_EQ(status.value("state", ""), "failed");
  EXPECT_EQ(status["error"].value("code", ""), "too_large") << status.dump();
}

TEST(DurabilityBinary, AnUnreachableRedisFailsTheStart) {
  TempDir dir;
  ServerProcess process(UNFOLD_SERVER_BINARY, {"--port", "0", "--data-dir", dir.path().string(), "--redis",
                                               "redis://127.0.0.1:1"});  // nothing listens on port 1
  EXPECT_EQ(process.read_all().find("listening"), std::string::npos);
  EXPECT_NE(process.wait(), 0);
}

TEST(DurabilityBinary, ApiKeysFileIsRequiredOnTheRealBinary) {
  TempDir dir;
  const auto keys = dir.path() / "keys.txt";
  {
    std::ofstream out(keys);
    out << "# build farm\nfarm-key-1\n\n";
  }
  ServerProcess process(UNFOLD_SERVER_BINARY, {"--port", "0", "--data-dir", (dir.path() / "data").string(),
                                               "--api-keys-file", keys.string(), "--quiet"});
  const int port = process.wait_for_port();
  ASSERT_GT(port, 0);
  httplib::Client client("127.0.0.1", port);
  EXPECT_EQ(client.Get("/v1/jobs")->status, 401);
  EXPECT_EQ(client.Get("/v1/jobs", {{"Authorization", "Bearer farm-key-1"}})->status, 200);
  EXPECT_EQ(client.Get("/healthz")->status, 200);
  EXPECT_EQ(process.stop(), 0);
}

TEST(DurabilityBinary, ServesHttpsWithASelfSignedCertificate) {
  if (std::system("command -v openssl > /dev/null 2>&1") != 0) GTEST_SKIP() << "openssl is not installed";
  TempDir dir;
  const std::string cert = (dir.path() / "cert.pem").string();
  const std::string key = (dir.path() / "key.pem").string();
  const std::string make = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -keyout " +
                           key + " -out " + cert + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0);
  ServerProcess process(UNFOLD_SERVER_BINARY, {"--port", "0", "--data-dir", (dir.path() / "data").string(),
                                               "--tls-cert", cert, "--tls-key", key, "--quiet"});
  const std::string line = process.read_line();
  const std::string prefix = "listening on https://127.0.0.1:";
  ASSERT_EQ(line.rfind(prefix, 0), 0u) << line;
  const int port = std::stoi(line.substr(prefix.size()));
  httplib::SSLClient tls("127.0.0.1", port);
  tls.enable_server_certificate_verification(false);
  auto res = tls.Get("/healthz");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 200);
  httplib::Client plain("127.0.0.1", port);
  EXPECT_FALSE(plain.Get("/healthz"));  // no plain HTTP on the TLS port
  EXPECT_EQ(process.stop(), 0);
}

TEST(DurabilityBinary, UnusableTlsFilesFailTheStart) {
  TempDir dir;
  ServerProcess process(UNFOLD_SERVER_BINARY, {"--port", "0", "--data-dir", (dir.path() / "data").string(),
                                               "--tls-cert", (dir.path() / "none.pem").string(), "--tls-key",
                                               (dir.path() / "none.key").string()});
  EXPECT_EQ(process.read_all().find("listening"), std::string::npos);
  EXPECT_NE(process.wait(), 0);
}

}  // namespace
}  // namespace unfold::server::test
