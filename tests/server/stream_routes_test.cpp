// Issue 6 routes over HTTP against an in-process server: the /events stream, signed job-end callbacks,
// POST /v1/unwrap, and /preview.png. Every JSON answer is checked against the proto schemas.
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "harness.h"
#include "support/json_schema.h"
#include "tiny_gltf.h"

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image.h>
#pragma GCC diagnostic pop

namespace unfold::server::test {
namespace {

using nlohmann::json;

void expect_error(const httplib::Result& res, int status, const std::string& code) {
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, status) << res->body;
  const json body = body_json(res);
  EXPECT_TRUE(unfold::testing::validate_against("schemas/error.schema.json", body).empty()) << res->body;
  EXPECT_EQ(body["error"].value("code", ""), code) << res->body;
}

void expect_status_document(const json& status) {
  const auto violations = unfold::testing::validate_against("schemas/job_status.schema.json", status);
  EXPECT_TRUE(violations.empty()) << status.dump() << ::testing::PrintToString(violations);
}

std::string post_job(const InProcessServer& server, const std::string& body, const std::string& query = "") {
  auto res = server.client().Post(("/v1/jobs" + query).c_str(), body, "model/gltf-binary");
  if (!res || res->status != 202) return "";
  return body_json(res).value("id", "");
}

std::string state_of(const InProcessServer& server, const std::string& id) {
  return body_json(server.client().Get(("/v1/jobs/" + id).c_str())).value("state", "");
}

//! An /events stream read on a thread of its own.
class EventReader {
 public:
  EventReader(const InProcessServer& server, const std::string& id, httplib::Headers headers = {}) {
    thread_ = std::thread([this, &server, id, headers] {
      auto client = server.client();
      auto res = client.Get(("/v1/jobs/" + id + "/events").c_str(), headers,
                            [this](const char* data, std::size_t length) {
                              std::lock_guard lock(mutex_);
                              text_.append(data, length);
                              return true;
                            });
      std::lock_guard lock(mutex_);
      ended_ = true;
      if (res) {
        status_ = res->status;
        content_type_ = res->get_header_value("Content-Type");
      }
    });
  }
  ~EventReader() { join(); }
  void join() {
    if (thread_.joinable()) thread_.join();
  }
  std::string text() const {
    std::lock_guard lock(mutex_);
    return text_;
  }
  bool ended() const {
    std::lock_guard lock(mutex_);
    return ended_;
  }
  int status() const { return status_; }
  const std::string& content_type() const { return content_type_; }

  //! The data of every "status" event, parsed.
  std::vector<json> events() const {
    std::vector<json> out;
    const std::string all = text();
    std::size_t start = 0;
    while (start < all.size()) {
      const auto end = all.find("\n\n", start);
      const std::string block = all.substr(start, end == std::string::npos ? std::string::npos : end - start);
      start = end == std::string::npos ? all.size() : end + 2;
      if (!block.starts_with("event: status\ndata: ")) continue;
      out.push_back(json::parse(block.substr(20), nullptr, false));
    }
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::string text_;
  bool ended_ = false;
  int status_ = 0;
  std::string content_type_;
  std::thread thread_;
};

int state_rank(const std::string& state) {
  if (state == "queued") return 0;
  if (state == "running") return 1;
  return 2;
}

ServerConfig config_in(const TempDir& dir) {
  ServerConfig config;
  config.data_dir = dir.path();
  config.workers = 1;
  return config;
}

// ---------------------------------------------------------------------------------------------- events

TEST(JobEventsRoute, StreamsEachChangeAndEndsAfterTheFinishedState) {
  TempDir dir;
  FakeRunner fake;
  fake.block = true;
  InProcessServer server(config_in(dir), fake.runner());
  const std::string id = post_job(server, fake_glb());
  ASSERT_FALSE(id.empty());
  EventReader reader(server, id);
  ASSERT_TRUE(eventually([&] { return reader.text().find("\"segment\"") != std::string::npos; }))
      << reader.text();
  EXPECT_FALSE(reader.ended());
  fake.release();
  ASSERT_TRUE(eventually([&] { return reader.ended(); }));
  reader.join();
  EXPECT_EQ(reader.status(), 200);
  EXPECT_EQ(reader.content_type().rfind("text/event-stream", 0), 0u) << reader.content_type();
  const auto events = reader.events();
  ASSERT_GE(events.size(), 2u) << reader.text();
  int rank = 0;
  double progress = 0.0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    expect_status_document(events[i]);
    EXPECT_EQ(events[i].value("id", ""), id);
    const int r = state_rank(events[i].value("state", ""));
    EXPECT_GE(r, rank) << "states go forward only";
    EXPECT_GE(events[i].value("progress", 0.0), progress) << "progress never goes back";
    rank = r;
    progress = events[i].value("progress", 0.0);
    if (i > 0) {
      EXPECT_NE(events[i], events[i - 1]) << "an event per change, not repeats";
    }
  }
  EXPECT_EQ(events.back().value("state", ""), "succeeded");
  EXPECT_EQ(events.back().value("progress", 0.0), 1.0);
  const bool saw_running_segment = std::any_of(events.begin(), events.end(), [](const json& e) {
    return e.value("state", "") == "running" && e.value("stage", "") == "segment";
  });
  EXPECT_TRUE(saw_running_segment) << reader.text();
}

TEST(JobEventsRoute, AFinishedJobGivesItsFinalStateAtOnce) {
  TempDir dir;
  FakeRunner fake;
  fake.outcome = FakeRunner::Outcome::fail_unprocessable;
  InProcessServer server(config_in(dir), fake.runner());
  const std::string id = post_job(server, fake_glb());
  ASSERT_TRUE(eventually([&] { return state_of(server, id) == "failed"; }));
  EventReader reader(server, id);
  reader.join();
  const auto events = reader.events();
  ASSERT_EQ(events.size(), 1u) << reader.text();
  expect_status_document(events[0]);
  EXPECT_EQ(events[0].value("state", ""), "failed");
  EXPECT_EQ(events[0]["error"].value("code", ""), "unprocessable");
}

TEST(JobEventsRoute, SendsHeartbeatsWhileNothingChanges) {
  TempDir dir;
  FakeRunner fake;
  fake.block = true;
  ServerConfig config = config_in(dir);
  config.events_heartbeat_s = 1;
  InProcessServer server(config, fake.runner());
  const std::string id = post_job(server, fake_glb());
  EventReader reader(server, id);
  EXPECT_TRUE(eventually([&] { return reader.text().find("\n: heartbeat\n\n") != std::string::npos; },
                         std::chrono::seconds(5)))
      << reader.text();
  fake.release();
  reader.join();
  ASSERT_FALSE(reader.events().empty());
  EXPECT_EQ(reader.events().back().value("state", ""), "succeeded");
}

TEST(JobEventsRoute, UnknownJobsAre404AndApiKeysApply) {
  TempDir dir;
  FakeRunner fake;
  ServerConfig config = config_in(dir);
  config.api_keys = {"k-123"};
  InProcessServer server(config, fake.runner());
  const httplib::Headers auth = {{"Authorization", "Bearer k-123"}};
  expect_error(server.client().Get("/v1/jobs/0123456789abcdef0123456789abcdef/events", auth), 404,
               "not_found");
  expect_error(server.client().Get("/v1/jobs/nope/events", auth), 404, "not_found");
  expect_error(server.client().Get("/v1/jobs/0123456789abcdef0123456789abcdef/events"), 401, "unauthorized");
  auto posted = server.client().Post("/v1/jobs", auth, fake_glb(), "model/gltf-binary");
  ASSERT_TRUE(posted);
  ASSERT_EQ(posted->status, 202) << posted->body;
  const std::string id = body_json(posted).value("id", "");
  expect_error(server.client().Get(("/v1/jobs/" + id + "/events").c_str()), 401, "unauthorized");
  EventReader reader(server, id, auth);
  reader.join();
  EXPECT_EQ(reader.status(), 200);
  ASSERT_FALSE(reader.events().empty()) << reader.text();
  EXPECT_EQ(reader.events().back().value("state", ""), "succeeded");
}

TEST(JobEventsRoute, StreamsEndWhenTheServerStops) {
  TempDir dir;
  FakeRunner fake;
  fake.block = true;
  ServerConfig config = config_in(dir);
  config.shutdown_grace_s = 0;  // the blocked job is interrupted at once
  auto server = std::make_unique<InProcessServer>(config, fake.runner());
  const std::string id = post_job(*server, fake_glb());
  auto reader = std::make_unique<EventReader>(*server, id);
  ASSERT_TRUE(eventually([&] { return reader->text().find("\"running\"") != std::string::npos; }));
  const auto start = std::chrono::steady_clock::now();
  server.reset();  // stop() closes the broadcaster; the drain interrupts the blocked job
  reader->join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_TRUE(reader->ended());
  fake.release();
}

// ------------------------------------------------------------------------------------------- callbacks

std::string hmac_sha256_hex(const std::string& key, const std::string& body) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()),
       reinterpret_cast<const unsigned char*>(body.data()), body.size(), digest, &length);
  std::string hex;
  char two[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(two, sizeof two, "%02x", digest[i]);
    hex += two;
  }
  return hex;
}

//! A tiny HTTP server that records the callbacks it receives; the first `failures` answers are 500.
class CallbackReceiver {
 public:
  struct Received {
    std::string body, signature, job_id, content_type, path;
  };
  explicit CallbackReceiver(int failures = 0) : failures_(failures) {
    http_.Post("/hook", [this](const httplib::Request& req, httplib::Response& res) {
      std::lock_guard lock(mutex_);
      received_.push_back({req.body, req.get_header_value("X-Unfold-Signature"),
                           req.get_header_value("X-Unfold-Job-Id"), req.get_header_value("Content-Type"),
                           req.target});
      res.status = static_cast<int>(received_.size()) <= failures_ ? 500 : 204;
    });
    port_ = http_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { http_.listen_after_bind(); });
    for (int i = 0; i < 500 && !http_.is_running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ~CallbackReceiver() {
    http_.stop();
    thread_.join();
  }
  //! The URL, percent-encoded as a query parameter value.
  std::string encoded_url() const {
    return "http%3A%2F%2F127.0.0.1%3A" + std::to_string(port_) + "%2Fhook%3Fsource%3Dunfold";
  }
  std::vector<Received> received() const {
    std::lock_guard lock(mutex_);
    return received_;
  }

 private:
  int failures_;
  httplib::Server http_;
  int port_ = 0;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<Received> received_;
};

TEST(JobCallbacks, PostsTheSignedFinalStatusAndRetriesAfterAFailure) {
  TempDir dir;
  FakeRunner fake;
  CallbackReceiver receiver(/*failures=*/1);
  ServerConfig config = config_in(dir);
  config.callback_secret = "s3cret-key";
  InProcessServer server(config, fake.runner());
  const std::string id = post_job(server, fake_glb(), "?callback_url=" + receiver.encoded_url());
  ASSERT_FALSE(id.empty());
  ASSERT_TRUE(eventually([&] { return receiver.received().size() >= 2; }, std::chrono::seconds(15)));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // no third delivery after the 2xx
  const auto received = receiver.received();
  ASSERT_EQ(received.size(), 2u);
  for (const auto& callback : received) {
    EXPECT_EQ(callback.path, "/hook?source=unfold");
    EXPECT_EQ(callback.job_id, id);
    EXPECT_EQ(callback.content_type, "application/json");
    // The signature, recomputed here from the raw body.
    EXPECT_EQ(callback.signature, "sha256=" + hmac_sha256_hex("s3cret-key", callback.body));
    EXPECT_NE(callback.signature, "sha256=" + hmac_sha256_hex("another-key", callback.body));
    const json status = json::parse(callback.body, nullptr, false);
    expect_status_document(status);
    EXPECT_EQ(status.value("id", ""), id);
    EXPECT_EQ(status.value("state", ""), "succeeded");
  }
  EXPECT_EQ(received[0].body, received[1].body) << "a retry sends the same bytes";
  // The status the callback carried is the one the API serves.
  EXPECT_EQ(json::parse(received[1].body), body_json(server.client().Get(("/v1/jobs/" + id).c_str())));
}

TEST(JobCallbacks, FailedJobsCallBackUnsignedWithoutASecret) {
  TempDir dir;
  FakeRunner fake;
  fake.outcome = FakeRunner::Outcome::fail_unprocessable;
  CallbackReceiver receiver;
  InProcessServer server(config_in(dir), fake.runner());
  const std::string id = post_job(server, fake_glb(), "?callback_url=" + receiver.encoded_url());
  ASSERT_TRUE(eventually([&] { return !receiver.received().empty(); }));
  const auto callback = receiver.received().front();
  EXPECT_EQ(callback.signature, "");
  const json status = json::parse(callback.body, nullptr, false);
  expect_status_document(status);
  EXPECT_EQ(status.value("state", ""), "failed");
  EXPECT_EQ(status["error"].value("code", ""), "unprocessable");
}

TEST(JobCallbacks, RefusesUrlsThatAreNotHttp) {
  TempDir dir;
  FakeRunner fake;
  InProcessServer server(config_in(dir), fake.runner());
  for (const std::string bad :
       {"ftp%3A%2F%2Fexample.com%2Fx", "http%3A%2F%2F", "file%3A%2F%2F%2Fetc%2Fpasswd",
        "http%3A%2F%2Fa%20b%2F", "http%3A%2F%2Fhost%3A99999%2F", "example.com%2Fhook",
        "http%3A%2F%2Fuser%3Apw%40host%2F"}) {
    auto res =
        server.client().Post(("/v1/jobs?callback_url=" + bad).c_str(), fake_glb(), "model/gltf-binary");
    expect_error(res, 400, "invalid_argument");
    EXPECT_EQ(body_json(res)["error"].value("pointer", ""), "/callback_url") << bad;
  }
  EXPECT_EQ(body_json(server.client().Get("/v1/jobs")).value("total", -1), 0) << "no job was made";
}

TEST(JobCallbacks, TheCallbackUrlIsPartOfTheRequestIdentity) {
  TempDir dir;
  FakeRunner fake;
  fake.block = true;
  InProcessServer server(config_in(dir), fake.runner());
  const std::string body = fake_glb();
  const std::string a = post_job(server, body, "?callback_url=http%3A%2F%2F127.0.0.1%3A9%2Fa");
  auto again =
      server.client().Post("/v1/jobs?callback_url=http%3A%2F%2F127.0.0.1%3A9%2Fa", body, "model/gltf-binary");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(body_json(again).value("id", ""), a);
  const std::string b = post_job(server, body, "?callback_url=http%3A%2F%2F127.0.0.1%3A9%2Fb");
  const std::string none = post_job(server, body);
  EXPECT_FALSE(a.empty());
  EXPECT_FALSE(b.empty());
  EXPECT_FALSE(none.empty());
  EXPECT_NE(a, b);
  EXPECT_NE(a, none);
  EXPECT_NE(b, none);
  fake.release();
}

// ---------------------------------------------------------------------------------------------- unwrap

TEST(SyncUnwrap, AnswersTheResultAndKeepsTheJob) {
  TempDir dir;
  FakeRunner fake;
  InProcessServer server(config_in(dir), fake.runner());
  auto res = server.client().Post("/v1/unwrap", fake_glb(), "model/gltf-binary");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->body, fake.output);
  EXPECT_EQ(res->get_header_value("Content-Type"), "model/gltf-binary");
  const std::string location = res->get_header_value("Location");
  ASSERT_EQ(location.rfind("/v1/jobs/", 0), 0u) << location;
  const std::string link = res->get_header_value("Link");
  EXPECT_NE(link.find("<" + location + "/metrics>; rel=\"metrics\""), std::string::npos) << link;
  const json status = body_json(server.client().Get(location.c_str()));
  expect_status_document(status);
  EXPECT_EQ(status.value("state", ""), "succeeded");
  EXPECT_EQ(body_json(server.client().Get((location + "/metrics").c_str())), fake.metrics);
  EXPECT_EQ(fake.calls(), 1);
  // The same request again is answered from the stored job, without running it again.
  auto replay = server.client().Post("/v1/unwrap", fake_glb(), "model/gltf-binary");
  ASSERT_TRUE(replay);
  EXPECT_EQ(replay->status, 200);
  EXPECT_EQ(replay->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(replay->get_header_value("Location"), location);
  EXPECT_EQ(fake.calls(), 1);
}

TEST(SyncUnwrap, AFailedJobIsTheRequestsError) {
  TempDir dir;
  FakeRunner fake;
  fake.outcome = FakeRunner::Outcome::fail_unprocessable;
  InProcessServer server(config_in(dir), fake.runner());
  auto res = server.client().Post("/v1/unwrap", fake_glb(), "model/gltf-binary");
  expect_error(res, 422, "unprocessable");
  EXPECT_FALSE(res->get_header_value("Location").empty());
  expect_error(server.client().Post("/v1/unwrap", "", "model/gltf-binary"), 400, "invalid_argument");
  expect_error(server.client().Post("/v1/unwrap?resolution=3", fake_glb(), "model/gltf-binary"), 400,
               "invalid_argument");
  expect_error(server.client().Get("/v1/unwrap"), 405, "method_not_allowed");
}

TEST(SyncUnwrap, RefusesLargeModelsAndPointsToTheJobsEndpoint) {
  TempDir dir;
  FakeRunner fake;
  ServerConfig config = config_in(dir);
  config.sync_max_triangles = 10;
  InProcessServer server(config, fake.runner());
  const std::string model = tiny_gltf(4);  // 32 triangles
  auto res = server.client().Post("/v1/unwrap", model, "model/gltf+json");
  expect_error(res, 422, "too_large");
  EXPECT_NE(body_json(res)["error"].value("message", "").find("/v1/jobs"), std::string::npos) << res->body;
  EXPECT_EQ(fake.calls(), 0);
  EXPECT_EQ(body_json(server.client().Get("/v1/jobs")).value("total", -1), 0);
  // The asynchronous endpoint takes it.
  auto async = server.client().Post("/v1/jobs", model, "model/gltf+json");
  ASSERT_TRUE(async);
  EXPECT_EQ(async->status, 202) << async->body;
  // Within the limit, the synchronous one does too.
  auto small = server.client().Post("/v1/unwrap", tiny_gltf(2, 1), "model/gltf+json");  // 8 triangles
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 200) << small->body;
}

TEST(SyncUnwrap, WaitsForAWorkerLikeAnyJob) {
  TempDir dir;
  FakeRunner fake;
  fake.block = true;
  InProcessServer server(config_in(dir), fake.runner());  // one worker
  const std::string first = post_job(server, fake_glb(20));
  ASSERT_TRUE(eventually([&] { return state_of(server, first) == "running"; }));
  int sync_status = 0;
  std::thread waiter([&] {
    auto res = server.client().Post("/v1/unwrap", fake_glb(30), "model/gltf-binary");
    sync_status = res ? res->status : -1;
  });
  // The synchronous job is queued behind the running one: the pool's single worker is not bypassed.
  json listing;
  EXPECT_TRUE(eventually([&] {
    listing = body_json(server.client().Get("/v1/jobs"));
    return listing.value("total", 0) == 2;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  listing = body_json(server.client().Get("/v1/jobs?state=queued"));
  EXPECT_EQ(listing.value("total", 0), 1) << listing.dump();
  EXPECT_EQ(fake.calls(), 1);
  fake.release();
  waiter.join();
  EXPECT_EQ(sync_status, 200);
  EXPECT_EQ(fake.calls(), 2);
}

TEST(SyncUnwrap, NeedsTheApiKey) {
  TempDir dir;
  FakeRunner fake;
  ServerConfig config = config_in(dir);
  config.api_keys = {"secret-k"};
  InProcessServer server(config, fake.runner());
  expect_error(server.client().Post("/v1/unwrap", fake_glb(), "model/gltf-binary"), 401, "unauthorized");
  auto ok = server.client().Post("/v1/unwrap", {{"Authorization", "Bearer secret-k"}}, fake_glb(),
                                 "model/gltf-binary");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(fake.calls(), 1);
}

// --------------------------------------------------------------------------------------------- preview

struct DecodedPng {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

DecodedPng decode_png(const std::string& bytes) {
  DecodedPng out;
  int channels = 0;
  unsigned char* pixels =
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                            static_cast<int>(bytes.size()), &out.width, &out.height, &channels, 4);
  if (!pixels) return out;
  out.rgba.assign(pixels, pixels + static_cast<std::size_t>(out.width) * out.height * 4);
  stbi_image_free(pixels);
  return out;
}

TEST(PreviewRoute, DrawsTheRealResultAtTheAtlasResolution) {
  TempDir dir;
  InProcessServer server(config_in(dir), unfold::run_job);
  const std::string id = post_job(server, tiny_gltf(6), "?resolution=256");
  ASSERT_FALSE(id.empty());
  ASSERT_TRUE(eventually([&] { return state_of(server, id) == "succeeded"; }, std::chrono::seconds(60)))
      << state_of(server, id);
  auto res = server.client().Get(("/v1/jobs/" + id + "/preview.png").c_str());
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
  const DecodedPng png = decode_png(res->body);
  ASSERT_EQ(png.width, 256);
  ASSERT_EQ(png.height, 256);
  // The corner pixel is the dark background; a good share of the atlas is painted in chart colours.
  const unsigned char* corner = png.rgba.data();
  EXPECT_LT(corner[0] + corner[1] + corner[2], 120);
  std::size_t painted = 0;
  for (std::size_t i = 0; i < png.rgba.size(); i += 4)
    painted +=
        (png.rgba[i] != corner[0] || png.rgba[i + 1] != corner[1] || png.rgba[i + 2] != corner[2]) ? 1 : 0;
  EXPECT_GT(painted, 256u * 256u / 10) << "a plane packs into a good part of the atlas";
  // ?size= overrides the resolution; the same request draws the same bytes.
  auto small = server.client().Get(("/v1/jobs/" + id + "/preview.png?size=64").c_str());
  ASSERT_TRUE(small);
  EXPECT_EQ(decode_png(small->body).width, 64);
  auto again = server.client().Get(("/v1/jobs/" + id + "/preview.png?size=64").c_str());
  EXPECT_EQ(again->body, small->body);
  expect_error(server.client().Get(("/v1/jobs/" + id + "/preview.png?size=8").c_str()), 400,
               "invalid_argument");
  expect_error(server.client().Get(("/v1/jobs/" + id + "/preview.png?size=big").c_str()), 400,
               "invalid_argument");
  // One primitive: ?primitive=0 draws the same picture; there is no primitive 1.
  auto first = server.client().Get(("/v1/jobs/" + id + "/preview.png?size=64&primitive=0").c_str());
  ASSERT_TRUE(first);
  EXPECT_EQ(first->body, small->body);
  expect_error(server.client().Get(("/v1/jobs/" + id + "/preview.png?primitive=1").c_str()), 400,
               "invalid_argument");
  expect_error(server.client().Get(("/v1/jobs/" + id + "/preview.png?primitive=-1").c_str()), 400,
               "invalid_argument");
}

TEST(PreviewRoute, IsAConflictUntilTheJobSucceeds) {
  TempDir dir;
  FakeRunner fake;
  fake.block = true;
  InProcessServer server(config_in(dir), fake.runner());
  const std::string id = post_job(server, fake_glb());
  expect_error(server.client().Get(("/v1/jobs/" + id + "/preview.png").c_str()), 409, "not_ready");
  expect_error(server.client().Get("/v1/jobs/0123456789abcdef0123456789abcdef/preview.png"), 404,
               "not_found");
  expect_error(server.client().Post(("/v1/jobs/" + id + "/preview.png").c_str(), "", "text/plain"), 405,
               "method_not_allowed");
  fake.release();
}

}  // namespace
}  // namespace unfold::server::test
