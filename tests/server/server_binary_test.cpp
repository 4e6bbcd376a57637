// The real unfold-server binary: started on an ephemeral port with a temporary data dir, driven over HTTP
// with corpus files, and stopped with SIGTERM (which must exit 0).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "harness.h"
#include "support/corpus.h"
#include "support/json_schema.h"
#include "support/server_process.h"

namespace unfold::server::test {
namespace {

using nlohmann::json;

//! The real binary under test, as a child process.
class ServerProcess : public testing_support::ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args, bool ignore_sigint = false)
      : testing_support::ServerProcess(UNFOLD_SERVER_BINARY, std::move(args), ignore_sigint) {}
};

class ServerBinaryTest : public ::testing::Test {
 protected:
  void start(std::vector<std::string> extra = {}, bool ignore_sigint = false) {
    std::vector<std::string> args = {"--host", "127.0.0.1",  "--port",
                                     "0",      "--data-dir", dir_.path().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    process_ = std::make_unique<ServerProcess>(args, ignore_sigint);
    port_ = process_->wait_for_port();
    ASSERT_GT(port_, 0) << "the server did not print its listening line";
  }
  void TearDown() override {
    if (process_) {
      EXPECT_EQ(process_->stop(), 0) << "SIGTERM must stop the server cleanly";
    }
  }

  httplib::Client client() {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(std::chrono::seconds(60));
    client.set_write_timeout(std::chrono::seconds(60));
    return client;
  }
  httplib::Result post_file(const std::string& rel, const std::string& query = "") {
    const auto bytes = corpus::read(rel);
    return client().Post(("/v1/jobs" + query).c_str(), std::string(bytes.begin(), bytes.end()),
                         "model/gltf-binary");
  }
  json status_of(const std::string& id) { return body_json(client().Get(("/v1/jobs/" + id).c_str())); }
  json wait_finished(const std::string& id, std::chrono::seconds limit = std::chrono::seconds(120)) {
    json status;
    eventually(
        [&] {
          status = status_of(id);
          const std::string state = status.value("state", "");
          return state == "succeeded" || state == "failed" || state == "cancelled";
        },
        limit);
    return status;
  }
  void expect_error(const httplib::Result& res, int status, const std::string& code) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, status) << res->body;
    const json body = body_json(res);
    const auto violations = unfold::testing::validate_against("schemas/error.schema.json", body);
    EXPECT_TRUE(violations.empty()) << res->body << ::testing::PrintToString(violations);
    EXPECT_EQ(body["error"].value("code", ""), code) << res->body;
  }
  void unwrap_and_check(const std::string& rel, const std::string& query = "",
                        const std::string& type = "model/gltf-binary") {
    UNFOLD_REQUIRE_CORPUS_FILE(rel);
    start({"--workers", "2"});
    auto res = post_file(rel, query);
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 202) << res->body;
    const std::string id = body_json(res).value("id", "");
    EXPECT_EQ(res->get_header_value("Location"), "/v1/jobs/" + id);
    const json status = wait_finished(id);
    EXPECT_TRUE(unfold::testing::validate_against("schemas/job_status.schema.json", status).empty())
        << status.dump();
    ASSERT_EQ(status.value("state", ""), "succeeded") << status.dump();

    auto result = client().Get(("/v1/jobs/" + id + "/result").c_str());
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 200);
    EXPECT_EQ(result->get_header_value("Content-Type"), type);
    if (type == "model/gltf-binary") {
      ASSERT_GE(result->body.size(), 12u);
      EXPECT_EQ(result->body.substr(0, 4), "glTF");
    } else {
      const json gltf = json::parse(result->body, nullptr, false);
      ASSERT_TRUE(gltf.is_object());
      EXPECT_EQ(gltf["asset"].value("version", ""), "2.0");
    }

    auto metrics = client().Get(("/v1/jobs/" + id + "/metrics").c_str());
    ASSERT_TRUE(metrics);
    EXPECT_EQ(metrics->status, 200);
    const json body = body_json(metrics);
    ASSERT_FALSE(body.is_discarded());
    const auto violations = unfold::testing::validate_against("schemas/metrics.schema.json", body);
    EXPECT_TRUE(violations.empty()) << ::testing::PrintToString(violations);
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> process_;
  int port_ = -1;
};

TEST_F(ServerBinaryTest, UnwrapsDuck) { unwrap_and_check("assets/Duck.glb"); }

TEST_F(ServerBinaryTest, UnwrapsDracoBox) { unwrap_and_check("draco/Box_Draco.glb"); }

TEST_F(ServerBinaryTest, UnwrapsRawDracoToGltfJson) {
  unwrap_and_check("draco/bunny_gltf.drc", "?format=gltf&resolution=512", "model/gltf+json");
}

TEST_F(ServerBinaryTest, ErrorsAreJsonWithTheirStatus) {
  start();
  expect_error(client().Post("/v1/jobs", "hello", "text/plain"), 415, "unsupported");
  expect_error(client().Post("/v1/jobs", "hello", "application/octet-stream"), 400, "malformed_input");
  expect_error(client().Post("/v1/jobs", "", "model/gltf-binary"), 400, "invalid_argument");
  expect_error(client().Post("/v1/jobs?resolution=1", "glTF", "model/gltf-binary"), 400, "malformed_input");
  expect_error(client().Get("/v1/jobs/0123456789abcdef0123456789abcdef"), 404, "not_found");
  expect_error(client().Get("/nowhere"), 404, "not_found");
  auto health = client().Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST_F(ServerBinaryTest, MalformedModelFailsTheJobWithAnInputError) {
  start();
  // A GLB header that is consistent but whose JSON chunk is garbage: accepted, then failed by the pipeline.
  std::string glb = fake_glb(20);
  auto res = client().Post("/v1/jobs", glb, "model/gltf-binary");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const std::string id = body_json(res).value("id", "");
  const json status = wait_finished(id, std::chrono::seconds(20));
  EXPECT_EQ(status.value("state", ""), "failed") << status.dump();
  expect_error(client().Get(("/v1/jobs/" + id + "/result").c_str()), 409, status["error"].value("code", "?"));
}

TEST_F(ServerBinaryTest, QueuedJobsWaitAndCancel) {
  const std::string big = "synthetic/indices_u32.glb";
  UNFOLD_REQUIRE_CORPUS_FILE(big);
  start({"--workers", "1", "--queue-size", "4"});
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    // Different options each time: the same bytes and options would be the same job (idempotency).
    auto res = post_file(big, "?padding=" + std::to_string(2 + i));
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 202) << res->body;
    ids.push_back(body_json(res).value("id", ""));
  }
  // With one worker the last job is still waiting behind the first two.
  const std::string& last = ids.back();
  expect_error(client().Get(("/v1/jobs/" + last + "/result").c_str()), 409, "not_ready");
  expect_error(client().Get(("/v1/jobs/" + last + "/metrics").c_str()), 409, "not_ready");
  for (auto it = ids.rbegin(); it != ids.rend(); ++it) {
    auto res = client().Delete(("/v1/jobs/" + *it).c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200) << res->body;
  }
  EXPECT_EQ(wait_finished(last).value("state", ""), "cancelled");
  EXPECT_EQ(wait_finished(ids[1]).value("state", ""), "cancelled");
  // The first job was running (or had finished already, the only other allowed outcome).
  const std::string first = wait_finished(ids[0]).value("state", "");
  EXPECT_TRUE(first == "cancelled" || first == "succeeded") << first;
  expect_error(client().Get(("/v1/jobs/" + last + "/result").c_str()), 409, "cancelled");
}

TEST_F(ServerBinaryTest, BodyOverTheLimitIs413) {
  const std::string big = "synthetic/indices_u32.glb";
  UNFOLD_REQUIRE_CORPUS_FILE(big);
  start({"--max-body-mb", "1"});
  expect_error(post_file(big), 413, "too_large");
  auto small = post_file("synthetic/indices_u8.glb");
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 202) << small->body;
}

TEST_F(ServerBinaryTest, SigintInterruptsTheRunningJobKeepsItQueuedAndExitsZero) {
  const std::string big = "synthetic/indices_u32.glb";
  UNFOLD_REQUIRE_CORPUS_FILE(big);
  start({"--workers", "1", "--shutdown-grace-s", "0"}, /*ignore_sigint=*/true);
  auto res = post_file(big);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const std::string id = body_json(res).value("id", "");
  ASSERT_TRUE(eventually([&] { return status_of(id).value("state", "") != "queued"; }));
  EXPECT_EQ(process_->stop(SIGINT), 0);
  process_.reset();
  std::ifstream in(dir_.path() / id / "status.json");
  const json persisted = json::parse(in, nullptr, false);
  const std::string state = persisted.value("state", "");
  // Interrupted by the shutdown (no grace) and kept as queued for the next start, unless it finished first.
  EXPECT_TRUE(state == "queued" || state == "succeeded") << persisted.dump();
}

TEST(ServerBinary, SigtermRightAfterStartupIsNotLost) {
  for (int i = 0; i < 3; ++i) {
    TempDir dir;
    ServerProcess process({"--port", "0", "--data-dir", dir.path().string()});
    ASSERT_GT(process.wait_for_port(), 0);
    EXPECT_EQ(process.stop(), 0);
  }
}

TEST(ServerBinary, HelpListsTheFlagsAndBadFlagsFail) {
  ServerProcess help({"--help"});
  const std::string text = help.read_all();
  EXPECT_EQ(help.wait(), 0);
  for (const char* flag : {"--host", "--port", "--workers", "--data-dir", "--max-body-mb", "--queue-size"})
    EXPECT_NE(text.find(flag), std::string::npos) << flag;
  ServerProcess bad({"--port", "banana"});
  EXPECT_NE(bad.wait(), 0);
}

}  // namespace
}  // namespace unfold::server::test
