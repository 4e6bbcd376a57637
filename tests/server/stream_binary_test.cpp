// The issue 6 endpoints on the real unfold-server binary with the real pipeline and corpus files: a
// synchronous unwrap whose Link leads to schema-valid metrics, that job's event stream and preview, and a
// signed callback received by a tiny HTTP server in the test.
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cstdio>
#include <mutex>
#include <regex>
#include <string>
#include <thread>

#include "harness.h"
#include "support/corpus.h"
#include "support/json_schema.h"
#include "support/server_process.h"

namespace unfold::server::test {
namespace {

using nlohmann::json;

class StreamBinaryTest : public ::testing::Test {
 protected:
  void start(std::vector<std::string> extra = {}) {
    server_ = std::make_unique<testing_support::LocalServer>(UNFOLD_SERVER_BINARY, dir_.path().string(),
                                                             std::move(extra));
    ASSERT_TRUE(server_->started());
  }
  void TearDown() override {
    if (server_) {
      EXPECT_EQ(server_->process().stop(), 0);
    }
  }
  httplib::Client client() const {
    httplib::Client client("127.0.0.1", server_->port());
    client.set_read_timeout(std::chrono::seconds(120));
    return client;
  }
  static std::string corpus_text(const std::string& rel) {
    const auto bytes = corpus::read(rel);
    return std::string(bytes.begin(), bytes.end());
  }

  TempDir dir_;
  std::unique_ptr<testing_support::LocalServer> server_;
};

std::uint32_t big_endian_u32(const std::string& bytes, std::size_t offset) {
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i) value = (value << 8) | static_cast<unsigned char>(bytes[offset + i]);
  return value;
}

TEST_F(StreamBinaryTest, SyncUnwrapThenMetricsEventsAndPreview) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/torus_genus1.glb");
  start({"--quiet", "--workers", "1"});
  auto res = client().Post("/v1/unwrap?resolution=512", corpus_text("synthetic/torus_genus1.glb"),
                           "model/gltf-binary");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body.substr(0, 300);
  EXPECT_EQ(res->get_header_value("Content-Type"), "model/gltf-binary");
  ASSERT_GE(res->body.size(), 12u);
  EXPECT_EQ(res->body.substr(0, 4), "glTF");
  std::smatch link;
  const std::string header = res->get_header_value("Link");
  ASSERT_TRUE(std::regex_search(header, link, std::regex("<([^>]+)>; rel=\"metrics\""))) << header;
  const std::string metrics_url = link[1];
  const json metrics = body_json(client().Get(metrics_url.c_str()));
  const auto violations = unfold::testing::validate_against("schemas/metrics.schema.json", metrics);
  EXPECT_TRUE(violations.empty()) << ::testing::PrintToString(violations);
  EXPECT_EQ(metrics["summary"].value("overlapping_pairs", -1), 0);

  const std::string job = res->get_header_value("Location");
  // The finished job's stream is its one final event.
  std::string stream;
  auto events = client().Get((job + "/events").c_str(), [&](const char* data, std::size_t length) {
    stream.append(data, length);
    return true;
  });
  ASSERT_TRUE(events);
  EXPECT_EQ(events->status, 200);
  ASSERT_EQ(stream.rfind("event: status\ndata: ", 0), 0u) << stream;
  const json final_status = json::parse(stream.substr(20, stream.find("\n\n") - 20), nullptr, false);
  EXPECT_TRUE(unfold::testing::validate_against("schemas/job_status.schema.json", final_status).empty());
  EXPECT_EQ(final_status.value("state", ""), "succeeded");

  // The preview: a PNG of the atlas resolution (the IHDR chunk holds width and height).
  auto preview = client().Get((job + "/preview.png").c_str());
  ASSERT_TRUE(preview);
  ASSERT_EQ(preview->status, 200) << preview->body.substr(0, 300);
  EXPECT_EQ(preview->get_header_value("Content-Type"), "image/png");
  ASSERT_GT(preview->body.size(), 24u);
  EXPECT_EQ(preview->body.substr(1, 3), "PNG");
  EXPECT_EQ(big_endian_u32(preview->body, 16), 512u);
  EXPECT_EQ(big_endian_u32(preview->body, 20), 512u);
}

TEST_F(StreamBinaryTest, SignedCallbackFromTheBinary) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/sphere_genus0.glb");
  std::mutex mutex;
  std::string body, signature;
  httplib::Server hook;
  hook.Post("/done", [&](const httplib::Request& req, httplib::Response& res) {
    std::lock_guard lock(mutex);
    body = req.body;
    signature = req.get_header_value("X-Unfold-Signature");
    res.status = 200;
  });
  const int port = hook.bind_to_any_port("127.0.0.1");
  std::thread listener([&] { hook.listen_after_bind(); });
  start({"--quiet", "--callback-secret", "binary-secret"});
  auto posted = client().Post(
      ("/v1/jobs?callback_url=http%3A%2F%2F127.0.0.1%3A" + std::to_string(port) + "%2Fdone").c_str(),
      corpus_text("synthetic/sphere_genus0.glb"), "model/gltf-binary");
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 202) << posted->body;
  const std::string id = body_json(posted).value("id", "");
  EXPECT_TRUE(eventually(
      [&] {
        std::lock_guard lock(mutex);
        return !body.empty();
      },
      std::chrono::seconds(120)));
  hook.stop();
  listener.join();
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  const std::string key = "binary-secret";
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()),
       reinterpret_cast<const unsigned char*>(body.data()), body.size(), digest, &length);
  std::string expected = "sha256=";
  char hex[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(hex, sizeof hex, "%02x", digest[i]);
    expected += hex;
  }
  EXPECT_EQ(signature, expected);
  const json status = json::parse(body, nullptr, false);
  EXPECT_TRUE(unfold::testing::validate_against("schemas/job_status.schema.json", status).empty()) << body;
  EXPECT_EQ(status.value("id", ""), id);
  EXPECT_EQ(status.value("state", ""), "succeeded");
}

}  // namespace
}  // namespace unfold::server::test
