// The service around the routes, in process with a fake runner: API keys, limits (triangles, uploads, time
// budget), idempotency, listing, readiness, Prometheus metrics, request ids, CORS, and the reload of the data
// directory after a restart (with the result TTL).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "harness.h"
#include "server/content_hash.h"
#include "server/triangle_count.h"
#include "support/json_schema.h"

namespace unfold::server::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

//! A GLB whose JSON chunk is `gltf` (padded to 4 bytes), and nothing else.
std::string glb_with_json(const json& gltf) {
  std::string text = gltf.dump();
  while (text.size() % 4 != 0) text += ' ';
  std::string bytes = "glTF";
  const auto put = [&](std::uint32_t value) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
  };
  put(2);
  put(static_cast<std::uint32_t>(20 + text.size()));
  put(static_cast<std::uint32_t>(text.size()));
  put(0x4E4F534Au);
  return bytes + text;
}

//! A glTF declaring one indexed triangle list of `indices` indices and one strip of `strip` vertices.
json declaring(std::uint64_t indices, std::uint64_t strip) {
  return {{"asset", {{"version", "2.0"}}},
          {"accessors", json::array({{{"count", 4}}, {{"count", indices}}, {{"count", strip}}})},
          {"meshes",
           json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}, {"indices", 1}},
                                                     {{"attributes", {{"POSITION", 2}}}, {"mode", 5}}})}}})}};
}

class OperationsTest : public ::testing::Test {
 protected:
  ServerConfig base_config() {
    ServerConfig config;
    config.data_dir = dir_.path();
    config.workers = 1;
    config.queue_size = 8;
    config.max_body_bytes = 1u << 20;
    config.log_requests = false;
    config.shutdown_grace_s = 0;
    return config;
  }
  void start(ServerConfig config) { server_ = std::make_unique<InProcessServer>(config, fake_.runner()); }
  void start() { start(base_config()); }
  void TearDown() override {
    fake_.release();
    server_.reset();
  }
  httplib::Client client() { return server_->client(); }
  httplib::Result post(const std::string& body, const std::string& query = "",
                       const httplib::Headers& headers = {}) {
    return client().Post(("/v1/jobs" + query).c_str(), headers, body, "model/gltf-binary");
  }
  std::string submit(const std::string& body, const std::string& query = "") {
    auto res = post(body, query);
    if (!res || res->status != 202) {
      ADD_FAILURE() << "POST failed: " << (res ? res->body : "no response");
      return "";
    }
    return body_json(res).value("id", "");
  }
  json status_of(const std::string& id) { return body_json(client().Get(("/v1/jobs/" + id).c_str())); }
  bool reaches(const std::string& id, const std::string& state) {
    return eventually([&] { return status_of(id).value("state", "") == state; });
  }
  void expect_error(const httplib::Result& res, int status, const std::string& code) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, status) << res->body;
    const json body = body_json(res);
    EXPECT_TRUE(unfold::testing::validate_against("schemas/error.schema.json", body).empty()) << res->body;
    EXPECT_EQ(body["error"].value("code", ""), code) << res->body;
  }

  TempDir dir_;
  FakeRunner fake_;
  std::unique_ptr<InProcessServer> server_;
};

TEST(TriangleCount, CountsListsStripsAndSkipsWhatItCannotRead) {
  const auto count = declared_triangles(glb_with_json(declaring(30, 7)));
  ASSERT_TRUE(count);
  EXPECT_EQ(*count, 10u + 5u);
  EXPECT_EQ(declared_triangles(declaring(9, 2).dump()), 3u);  // glTF JSON; a 2-vertex strip has none
  EXPECT_FALSE(declared_triangles("DRACO...."));
  EXPECT_FALSE(declared_triangles(fake_glb(20)));  // no JSON chunk
}

TEST(ContentHash, DependsOnBytesAndOptionsAndTheirBoundary) {
  const std::vector<std::uint8_t> ab = {'a', 'b'};
  const std::vector<std::uint8_t> a = {'a'};
  const std::string h = content_hash(ab, "{}");
  EXPECT_EQ(h.size(), 64u);
  EXPECT_EQ(h, content_hash(ab, "{}"));
  EXPECT_NE(h, content_hash(ab, "{ }"));
  EXPECT_NE(content_hash(a, "b{}"), content_hash(ab, "{}"));  // the length prefix separates the parts
  EXPECT_TRUE(constant_time_equal("key-1", "key-1"));
  EXPECT_FALSE(constant_time_equal("key-1", "key-2"));
  EXPECT_FALSE(constant_time_equal("key-1", "key-10"));
}

TEST_F(OperationsTest, WithApiKeysEveryEndpointButHealthIs401) {
  ServerConfig config = base_config();
  config.api_keys = {"first-key", "second-key"};
  start(config);
  const std::string some_job = "/v1/jobs/0123456789abcdef0123456789abcdef";
  struct Call {
    std::string method, path;
  };
  const std::vector<Call> calls = {
      {"POST", "/v1/jobs"}, {"GET", "/v1/jobs"},           {"GET", some_job},
      {"DELETE", some_job}, {"GET", some_job + "/result"}, {"GET", some_job + "/metrics"},
      {"GET", "/metrics"},  {"GET", "/v1/openapi.json"},   {"GET", "/nowhere"},
      {"GET", "/readyz"},   {"POST", "/v1/unwrap"},        {"GET", some_job + "/events"},
      {"GET", some_job + "/preview.png"}};
  const auto send = [&](const Call& call, const httplib::Headers& headers) -> httplib::Result {
    if (call.method == "POST")
      return client().Post(call.path.c_str(), headers, fake_glb(), "model/gltf-binary");
    if (call.method == "DELETE") return client().Delete(call.path.c_str(), headers);
    return client().Get(call.path.c_str(), headers);
  };
  for (const Call& call : calls) {
    SCOPED_TRACE(call.method + " " + call.path);
    expect_error(send(call, {}), 401, "unauthorized");
    expect_error(send(call, {{"Authorization", "Bearer wrong-key"}}), 401, "unauthorized");
    expect_error(send(call, {{"Authorization", "first-key"}}), 401, "unauthorized");  // not a Bearer
    auto ok = send(call, {{"Authorization", "Bearer second-key"}});
    ASSERT_TRUE(ok);
    EXPECT_NE(ok->status, 401) << ok->body;
  }
  auto health = client().Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(fake_.calls() <= 1, true);
}

TEST_F(OperationsTest, ModelsOverTheTriangleLimitAre422AtPost) {
  ServerConfig config = base_config();
  config.max_triangles = 14;
  start(config);
  expect_error(post(glb_with_json(declaring(30, 7))), 422, "too_large");  // 15 triangles
  EXPECT_EQ(fake_.calls(), 0);
  EXPECT_TRUE(fs::is_empty(dir_.path()));           // refused before anything was stored
  auto ok = post(glb_with_json(declaring(27, 7)));  // 14
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 202) << ok->body;
}

TEST_F(OperationsTest, UploadsBeyondTheLimitAre503WithRetryAfter) {
  ServerConfig config = base_config();
  config.max_uploads = 1;
  start(config);
  // A first upload that announces more bytes than it sends holds the only slot.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(server_->port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  const std::string head =
      "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf-binary\r\nContent-Length: "
      "1000\r\n\r\nglTF";
  ASSERT_EQ(write(fd, head.data(), head.size()), static_cast<ssize_t>(head.size()));
  ASSERT_TRUE(eventually([&] {
    auto res = client().Get("/metrics");
    return res && res->body.find("\nunfold_uploads_in_flight 1\n") != std::string::npos;
  }));
  auto refused = post(fake_glb());
  expect_error(refused, 503, "too_many_uploads");
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  close(fd);  // the slot is released with the connection
  EXPECT_TRUE(eventually([&] {
    auto res = post(fake_glb());
    return res && res->status == 202;
  }));
}

TEST_F(OperationsTest, JobOverItsTimeBudgetFailsWithTimeout) {
  ServerConfig config = base_config();
  config.job_timeout_s = 1;
  fake_.block = true;  // never released: only the deadline ends it
  start(config);
  const std::string id = submit(fake_glb());
  ASSERT_TRUE(reaches(id, "failed"));
  const json status = status_of(id);
  EXPECT_EQ(status["error"].value("code", ""), "timeout") << status.dump();
  expect_error(client().Get(("/v1/jobs/" + id + "/result").c_str()), 409, "timeout");
}

TEST_F(OperationsTest, SameBytesAndOptionsAreTheSameJobAndIdempotencyKeysAreHonoured) {
  start();
  const std::string id = submit(fake_glb(30));
  ASSERT_TRUE(reaches(id, "succeeded"));
  auto again = post(fake_glb(30));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);  // finished already
  EXPECT_EQ(body_json(again).value("id", ""), id);
  EXPECT_EQ(again->get_header_value("Location"), "/v1/jobs/" + id);
  // Explicit defaults are the same canonical options.
  EXPECT_EQ(body_json(post(fake_glb(30), "?padding=2")).value("id", ""), id);
  const std::string other = submit(fake_glb(30), "?padding=3");
  EXPECT_NE(other, id);
  EXPECT_EQ(fake_.calls() >= 1, true);
  ASSERT_TRUE(reaches(other, "succeeded"));
  EXPECT_EQ(fake_.calls(), 2);  // the repeats computed nothing

  auto keyed = post(fake_glb(31), "", {{"Idempotency-Key", "build-42"}});
  ASSERT_TRUE(keyed);
  ASSERT_EQ(keyed->status, 202);
  const std::string keyed_id = body_json(keyed).value("id", "");
  auto replay = post(fake_glb(32), "", {{"Idempotency-Key", "build-42"}});  // another body, same key
  ASSERT_TRUE(replay);
  EXPECT_EQ(body_json(replay).value("id", ""), keyed_id);
}

TEST_F(OperationsTest, IdenticalRequestsAtOnceMakeOneJob) {
  start();
  std::vector<std::string> ids(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < ids.size(); ++i)
    threads.emplace_back([&, i] {
      auto res = post(fake_glb(90));
      if (res) ids[i] = body_json(res).value("id", "");
    });
  for (auto& thread : threads) thread.join();
  for (const auto& id : ids) EXPECT_EQ(id, ids[0]);
  EXPECT_TRUE(is_valid_job_id(ids[0]));
  ASSERT_TRUE(reaches(ids[0], "succeeded"));
  EXPECT_EQ(fake_.calls(), 1);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_.path()), fs::directory_iterator()), 1);
}

TEST_F(OperationsTest, ListingPagesAndFilters) {
  start();
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(submit(fake_glb(40 + i)));
  for (const auto& id : ids) ASSERT_TRUE(reaches(id, "succeeded"));
  auto first = body_json(client().Get("/v1/jobs?limit=2"));
  ASSERT_TRUE(first.is_object()) << first.dump();
  EXPECT_EQ(first.value("total", 0), 3);
  ASSERT_EQ(first["jobs"].size(), 2u);
  EXPECT_EQ(first["jobs"][0].value("id", ""), ids[0]);  // oldest first
  EXPECT_EQ(first.value("next_offset", 0), 2);
  EXPECT_TRUE(unfold::testing::validate_against("schemas/job_list.schema.json", first).empty())
      << first.dump();
  auto second = body_json(client().Get("/v1/jobs?limit=2&offset=2"));
  ASSERT_EQ(second["jobs"].size(), 1u);
  EXPECT_EQ(second["jobs"][0].value("id", ""), ids[2]);
  EXPECT_FALSE(second.contains("next_offset"));
  EXPECT_TRUE(unfold::testing::validate_against("schemas/job_list.schema.json", second).empty())
      << second.dump();
  EXPECT_EQ(body_json(client().Get("/v1/jobs?state=succeeded")).value("total", 0), 3);
  EXPECT_EQ(body_json(client().Get("/v1/jobs?state=queued")).value("total", -1), 0);
  expect_error(client().Get("/v1/jobs?state=done"), 400, "invalid_argument");
  expect_error(client().Get("/v1/jobs?limit=0"), 400, "invalid_argument");
  expect_error(client().Get("/v1/jobs?colour=red"), 400, "invalid_argument");
}

TEST_F(OperationsTest, ReadinessFollowsTheQueue) {
  ServerConfig config = base_config();
  config.queue_size = 1;
  fake_.block = true;
  start(config);
  EXPECT_EQ(client().Get("/readyz")->status, 200);
  const std::string running = submit(fake_glb(50));
  ASSERT_TRUE(reaches(running, "running"));
  submit(fake_glb(51));  // fills the queue
  expect_error(client().Get("/readyz"), 503, "unavailable");
  EXPECT_EQ(client().Get("/healthz")->status, 200);  // alive all the same
  fake_.release();
  EXPECT_TRUE(eventually([&] { return client().Get("/readyz")->status == 200; }));
}

TEST_F(OperationsTest, PrometheusMetricsCountJobsBytesAndRejections) {
  fake_.metrics = {{"timings", {{"import", 0.002}, {"segment", 0.3}, {"total", 0.4}}}};
  start();
  const std::string body = fake_glb(60);
  const std::string id = submit(body);
  ASSERT_TRUE(reaches(id, "succeeded"));
  auto result = client().Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(result);
  client().Post("/v1/jobs", std::string(2u << 20, 'x'), "model/gltf-binary");  // 413
  client().Post("/v1/jobs", "hello", "text/plain");                            // 415
  auto res = client().Get("/metrics");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_TRUE(res->get_header_value("Content-Type").starts_with("text/plain"))
      << res->get_header_value("Content-Type");
  const std::string& text = res->body;
  const auto has = [&](const std::string& line) { return text.find(line + "\n") != std::string::npos; };
  EXPECT_TRUE(has("unfold_jobs{state=\"succeeded\"} 1")) << text;
  EXPECT_TRUE(has("unfold_jobs{state=\"running\"} 0")) << text;
  EXPECT_TRUE(has("unfold_queue_depth 0")) << text;
  // Every body read counts: the job's and the refused "hello" (the 413 body was never read in full).
  EXPECT_TRUE(has("unfold_bytes_in_total " + std::to_string(body.size() + 5))) << text;
  EXPECT_TRUE(has("unfold_bytes_out_total " + std::to_string(result->body.size()))) << text;
  EXPECT_TRUE(has("unfold_rejections_total{reason=\"too_large\"} 1")) << text;
  EXPECT_TRUE(has("unfold_rejections_total{reason=\"unsupported\"} 1")) << text;
  EXPECT_TRUE(has("unfold_stage_duration_seconds_bucket{stage=\"import\",le=\"0.001\"} 0")) << text;
  EXPECT_TRUE(has("unfold_stage_duration_seconds_bucket{stage=\"import\",le=\"0.005\"} 1")) << text;
  EXPECT_TRUE(has("unfold_stage_duration_seconds_bucket{stage=\"segment\",le=\"+Inf\"} 1")) << text;
  EXPECT_TRUE(has("unfold_stage_duration_seconds_count{stage=\"segment\"} 1")) << text;
  EXPECT_EQ(text.find("stage=\"total\""), std::string::npos);  // stages only
}

TEST_F(OperationsTest, RequestIdsAreEchoedOrGenerated) {
  start();
  auto echoed = client().Get("/healthz", {{"X-Request-Id", "abc-123"}});
  ASSERT_TRUE(echoed);
  EXPECT_EQ(echoed->get_header_value("X-Request-Id"), "abc-123");
  auto generated = client().Get("/nowhere");
  ASSERT_TRUE(generated);
  EXPECT_TRUE(is_valid_job_id(generated->get_header_value("X-Request-Id")));
  auto other = client().Get("/nowhere");
  EXPECT_NE(other->get_header_value("X-Request-Id"), generated->get_header_value("X-Request-Id"));
}

TEST_F(OperationsTest, CorsIsOffUnlessAnOriginIsConfigured) {
  start();
  auto plain = client().Get("/healthz", {{"Origin", "https://example.com"}});
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->has_header("Access-Control-Allow-Origin"));
  server_.reset();
  ServerConfig config = base_config();
  config.cors_origin = "https://tools.example.com";
  start(config);
  auto cors = client().Get("/healthz", {{"Origin", "https://tools.example.com"}});
  ASSERT_TRUE(cors);
  EXPECT_EQ(cors->get_header_value("Access-Control-Allow-Origin"), "https://tools.example.com");
  auto preflight = client().Options(
      "/v1/jobs", {{"Origin", "https://tools.example.com"}, {"Access-Control-Request-Method", "POST"}});
  ASSERT_TRUE(preflight);
  EXPECT_EQ(preflight->status, 204);
  EXPECT_NE(preflight->get_header_value("Access-Control-Allow-Methods").find("POST"), std::string::npos);
}

TEST_F(OperationsTest, RestartServesFinishedJobsAndRunsInterruptedOnes) {
  start();
  const std::string done = submit(fake_glb(70));
  ASSERT_TRUE(reaches(done, "succeeded"));
  const std::string done_result = client().Get(("/v1/jobs/" + done + "/result").c_str())->body;
  fake_.block = true;
  const std::string interrupted = submit(fake_glb(71));
  ASSERT_TRUE(reaches(interrupted, "running"));
  const std::string waiting = submit(fake_glb(72));
  server_.reset();  // grace 0: the running job is interrupted, both stay queued on disk
  for (const auto& id : {interrupted, waiting}) {
    std::ifstream in(dir_.path() / id / "status.json");
    EXPECT_EQ(json::parse(in, nullptr, false).value("state", ""), "queued") << id;
  }
  fake_.block = false;
  fake_.release();
  const int calls_before = fake_.calls();
  start();
  EXPECT_EQ(status_of(done).value("state", ""), "succeeded");
  EXPECT_EQ(client().Get(("/v1/jobs/" + done + "/result").c_str())->body, done_result);
  ASSERT_TRUE(reaches(interrupted, "succeeded"));
  ASSERT_TRUE(reaches(waiting, "succeeded"));
  EXPECT_EQ(fake_.calls() - calls_before, 2);
  auto result = client().Get(("/v1/jobs/" + interrupted + "/result").c_str());
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  // The content-hash index was reloaded too: resubmitting the finished input is the finished job.
  EXPECT_EQ(body_json(post(fake_glb(70))).value("id", ""), done);
  // A folder that never got its status.json (a crash inside create) is not a job and is removed.
  fs::create_directories(dir_.path() / "0123456789abcdef0123456789abcdef");
  server_.reset();
  start();
  EXPECT_FALSE(fs::exists(dir_.path() / "0123456789abcdef0123456789abcdef"));
}

TEST_F(OperationsTest, FinishedJobsPastTheirTtlAreDeleted) {
  start();
  const std::string id = submit(fake_glb(80));
  ASSERT_TRUE(reaches(id, "succeeded"));
  server_.reset();
  ServerConfig config = base_config();
  config.result_ttl_s = 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  start(config);  // the startup sweep
  expect_error(client().Get(("/v1/jobs/" + id).c_str()), 404, "not_found");
  EXPECT_FALSE(fs::exists(dir_.path() / id));
  // The periodic sweep, for a job that finishes while the server runs.
  const std::string fresh = submit(fake_glb(81));
  ASSERT_TRUE(reaches(fresh, "succeeded"));
  EXPECT_TRUE(eventually([&] { return !fs::exists(dir_.path() / fresh); }, std::chrono::seconds(10)));
  expect_error(client().Get(("/v1/jobs/" + fresh).c_str()), 404, "not_found");
}

}  // namespace
}  // namespace unfold::server::test
