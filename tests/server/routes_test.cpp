// The HTTP routes over a real socket, with a fake job runner: status codes, bodies against the schemas,
// what lands on disk, queueing, cancellation, and the error paths.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "harness.h"
#include "support/json_schema.h"

namespace unfold::server::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

#define EXPECT_VALID(schema, value)                                                                      \
  do {                                                                                                   \
    const auto violations_ = ::unfold::testing::validate_against(schema, value);                         \
    EXPECT_TRUE(violations_.empty()) << (value).dump() << "\n" << ::testing::PrintToString(violations_); \
  } while (false)

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::size_t count_job_dirs(const fs::path& root) {
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(root)) n += entry.is_directory() ? 1 : 0;
  return n;
}

class RoutesTest : public ::testing::Test {
 protected:
  void start(std::size_t workers = 2, std::size_t queue_size = 8, std::size_t max_body = 1u << 20) {
    ServerConfig config;
    config.data_dir = dir_.path();
    config.workers = static_cast<int>(workers);
    config.queue_size = queue_size;
    config.max_body_bytes = max_body;
    server_ = std::make_unique<InProcessServer>(config, fake_.runner());
  }
  void TearDown() override {
    fake_.release();
    server_.reset();
  }

  httplib::Result post(const std::string& body, const std::string& query = "",
                       const std::string& type = "model/gltf-binary") {
    return client().Post(("/v1/jobs" + query).c_str(), body, type.c_str());
  }
  httplib::Client client() { return server_->client(); }

  json status_of(const std::string& id) { return body_json(client().Get(("/v1/jobs/" + id).c_str())); }
  bool reaches(const std::string& id, const std::string& state) {
    return eventually([&] { return status_of(id).value("state", "") == state; });
  }
  std::string submit_ok(const std::string& query = "") {
    // A distinct body each time: identical bodies and options are the same job (content-hash idempotency).
    auto res = post(fake_glb(20 + distinct_++), query);
    if (!res || res->status != 202) {
      ADD_FAILURE() << "POST failed: " << (res ? res->body : "no response");
      return "";
    }
    return body_json(res).value("id", "");
  }
  void expect_error(const httplib::Result& res, int status, const std::string& code) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, status) << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
    const json body = body_json(res);
    EXPECT_VALID("schemas/error.schema.json", body);
    EXPECT_EQ(body["error"].value("code", ""), code) << res->body;
  }

  TempDir dir_;
  FakeRunner fake_;
  std::unique_ptr<InProcessServer> server_;
  std::size_t distinct_ = 0;  //!< makes each submitted body different
};

TEST_F(RoutesTest, HealthAndOpenApi) {
  start();
  auto health = client().Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(body_json(health), json({{"status", "ok"}}));
  auto openapi = client().Get("/v1/openapi.json");
  ASSERT_TRUE(openapi);
  EXPECT_EQ(openapi->status, 200);
  const json doc = body_json(openapi);
  EXPECT_EQ(doc.value("openapi", ""), "3.1.0");
  EXPECT_TRUE(doc["paths"].contains("/v1/jobs/{id}/result"));
}

TEST_F(RoutesTest, UnknownRouteIsJson404) {
  start();
  expect_error(client().Get("/v2/nothing"), 404, "not_found");
  expect_error(client().Get("/v1/jobs/0123456789abcdef0123456789abcdef/nothing"), 404, "not_found");
  expect_error(client().Put("/elsewhere", "x", "text/plain"), 404, "not_found");
  expect_error(client().Post("/elsewhere", "x", "text/plain"), 404, "not_found");
}

TEST_F(RoutesTest, KnownPathWithAnotherMethodIs405WithAllow) {
  start();
  auto put = client().Put("/v1/jobs", fake_glb(), "model/gltf-binary");
  expect_error(put, 405, "method_not_allowed");
  EXPECT_EQ(put->get_header_value("Allow"), "GET, POST");
  auto post_job = client().Post("/v1/jobs/0123456789abcdef0123456789abcdef", "", "text/plain");
  expect_error(post_job, 405, "method_not_allowed");
  EXPECT_EQ(post_job->get_header_value("Allow"), "GET, DELETE");
  expect_error(client().Delete("/healthz"), 405, "method_not_allowed");
  EXPECT_EQ(count_job_dirs(dir_.path()), 0u);
}

TEST_F(RoutesTest, AcceptedJobIsStoredBeforeTheReplyAndSucceeds) {
  start();
  const std::string body = fake_glb(100);
  auto res = post(body, "?resolution=512&padding=4");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 202) << res->body;
  const json status = body_json(res);
  EXPECT_VALID("schemas/job_status.schema.json", status);
  const std::string id = status.value("id", "");
  ASSERT_TRUE(is_valid_job_id(id));
  EXPECT_EQ(res->get_header_value("Location"), "/v1/jobs/" + id);
  EXPECT_EQ(status["links"].value("result", ""), "/v1/jobs/" + id + "/result");

  // Written before the 202: input, canonical options, a status document.
  const fs::path job = dir_.path() / id;
  EXPECT_EQ(read_file(job / "input.bin"), body);
  const json options = json::parse(read_file(job / "options.json"));
  EXPECT_EQ(options.value("resolution", 0), 512);
  EXPECT_EQ(options.value("padding", 0), 4);
  EXPECT_VALID("schemas/options.schema.json", options);
  EXPECT_VALID("schemas/job_status.schema.json", json::parse(read_file(job / "status.json")));

  ASSERT_TRUE(reaches(id, "succeeded"));
  const json done = status_of(id);
  EXPECT_VALID("schemas/job_status.schema.json", done);
  EXPECT_EQ(done.value("progress", 0.0), 1.0);
  EXPECT_TRUE(done.contains("started_at") && done.contains("finished_at"));
  EXPECT_FALSE(done.contains("error"));
  EXPECT_EQ(fake_.last_input_size(), body.size());

  auto result = client().Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_EQ(result->body, fake_.output);
  auto metrics = client().Get(("/v1/jobs/" + id + "/metrics").c_str());
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 200);
  EXPECT_EQ(body_json(metrics), fake_.metrics);
  EXPECT_TRUE(eventually([&] {
    return json::parse(read_file(job / "status.json"), nullptr, false).value("state", "") == "succeeded";
  }));
  EXPECT_EQ(read_file(job / "result.glb"), fake_.output);
}

TEST_F(RoutesTest, GltfFormatIsServedAsGltfJson) {
  start();
  fake_.output = R"({"asset":{"version":"2.0"}})";
  const std::string id = submit_ok("?format=gltf");
  ASSERT_TRUE(reaches(id, "succeeded"));
  auto result = client().Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("Content-Type"), "model/gltf+json");
  EXPECT_EQ(result->body, fake_.output);
}

TEST_F(RoutesTest, BodiesThatAreNotModelsAreRefusedWithoutAJob) {
  start();
  expect_error(post(""), 400, "invalid_argument");
  expect_error(post("hello world", "", "text/plain"), 415, "unsupported");
  expect_error(post("hello world", "", "application/octet-stream"), 400, "malformed_input");
  std::string truncated = fake_glb(100);
  truncated.resize(60);
  expect_error(post(truncated), 400, "malformed_input");
  EXPECT_EQ(count_job_dirs(dir_.path()), 0u);
  EXPECT_EQ(fake_.calls(), 0);
}

TEST_F(RoutesTest, MagicBytesWinOverAWrongContentType) {
  start();
  auto glb = post(fake_glb(20000), "", "application/x-www-form-urlencoded");  // curl's default type
  ASSERT_TRUE(glb);
  EXPECT_EQ(glb->status, 202) << glb->body;
  auto gltf = post("  {\"asset\":{\"version\":\"2.0\"}}", "", "text/plain");
  ASSERT_TRUE(gltf);
  EXPECT_EQ(gltf->status, 202) << gltf->body;
  auto drc = post("DRACO\x02\x02", "", "");
  ASSERT_TRUE(drc);
  EXPECT_EQ(drc->status, 202) << drc->body;
}

TEST_F(RoutesTest, BadOptionsAreNamed) {
  start();
  for (const std::string query : {"?resolution=5", "?resolution=abc", "?padding=65", "?method=magic",
                                  "?uv_set=9", "?format=obj", "?color=red"}) {
    auto res = post(fake_glb(), query);
    expect_error(res, 400, "invalid_argument");
    const std::string key = query.substr(1, query.find('=') - 1);
    EXPECT_NE(body_json(res)["error"].value("message", "").find(key), std::string::npos)
        << query << ": " << res->body;
  }
  expect_error(post(fake_glb(), "?padding=1&padding=2"), 400, "invalid_argument");
  EXPECT_EQ(count_job_dirs(dir_.path()), 0u);
}

TEST_F(RoutesTest, TooLargeBodyIs413Json) {
  start(1, 8, 1u << 20);
  expect_error(post(fake_glb((1u << 20) + 1)), 413, "too_large");
  EXPECT_EQ(count_job_dirs(dir_.path()), 0u);
  auto fits = post(fake_glb((1u << 20) - 64));
  ASSERT_TRUE(fits);
  EXPECT_EQ(fits->status, 202);
}

TEST_F(RoutesTest, UnknownAndInvalidIdsAre404) {
  start();
  expect_error(client().Get("/v1/jobs/0123456789abcdef0123456789abcdef"), 404, "not_found");
  expect_error(client().Get("/v1/jobs/0123456789ABCDEF0123456789ABCDEF"), 404, "not_found");
  expect_error(client().Get("/v1/jobs/..%2F..%2Fetc/result"), 404, "not_found");
  expect_error(client().Get("/v1/jobs/xyz/metrics"), 404, "not_found");
  expect_error(client().Delete("/v1/jobs/0123456789abcdef0123456789abcdef"), 404, "not_found");
}

TEST_F(RoutesTest, QueuedAndRunningJobsCancelAndResultsWaitForSuccess) {
  fake_.block = true;
  start(/*workers=*/1);
  const std::string running = submit_ok();
  ASSERT_TRUE(reaches(running, "running"));
  const std::string queued = submit_ok();
  EXPECT_EQ(status_of(queued).value("state", ""), "queued");

  // Not finished: 409 not_ready for both.
  expect_error(client().Get(("/v1/jobs/" + queued + "/result").c_str()), 409, "not_ready");
  expect_error(client().Get(("/v1/jobs/" + running + "/metrics").c_str()), 409, "not_ready");

  // Progress of the running job: segment at 0.5 is (1 + 0.5) / 6 overall; the sub-stage is not shown. The
  // job is running before its first report lands, so wait for the report (a slow build can see the gap).
  ASSERT_TRUE(eventually([&] { return status_of(running).value("stage", "") == "segment"; }));
  const json progress = status_of(running);
  EXPECT_EQ(progress.value("stage", ""), "segment");
  EXPECT_NEAR(progress.value("progress", 0.0), 0.25, 1e-9);

  // A queued job cancels at once.
  auto cancel_queued = client().Delete(("/v1/jobs/" + queued).c_str());
  ASSERT_TRUE(cancel_queued);
  EXPECT_EQ(cancel_queued->status, 200);
  const json cancelled = body_json(cancel_queued);
  EXPECT_VALID("schemas/job_status.schema.json", cancelled);
  EXPECT_EQ(cancelled.value("state", ""), "cancelled");
  EXPECT_EQ(cancelled["error"].value("code", ""), "cancelled");
  expect_error(client().Get(("/v1/jobs/" + queued + "/result").c_str()), 409, "cancelled");

  // A running job stops at its next check.
  auto cancel_running = client().Delete(("/v1/jobs/" + running).c_str());
  ASSERT_TRUE(cancel_running);
  EXPECT_EQ(cancel_running->status, 200);
  ASSERT_TRUE(reaches(running, "cancelled"));
  EXPECT_EQ(fake_.calls(), 1);  // the queued job never ran

  // Idempotent: deleting a finished job returns its status unchanged.
  auto again = client().Delete(("/v1/jobs/" + running).c_str());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(body_json(again).value("state", ""), "cancelled");
  EXPECT_TRUE(eventually([&] {
    return json::parse(read_file(dir_.path() / running / "status.json"), nullptr, false).value("state", "") ==
           "cancelled";
  }));
}

TEST_F(RoutesTest, FullQueueIs503WithRetryAfter) {
  fake_.block = true;
  start(/*workers=*/1, /*queue_size=*/1);
  const std::string running = submit_ok();
  ASSERT_TRUE(reaches(running, "running"));
  const std::string queued = submit_ok();
  auto refused = post(fake_glb(20 + distinct_++));
  expect_error(refused, 503, "queue_full");
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(count_job_dirs(dir_.path()), 2u);  // the refused job left nothing behind
  fake_.release();
  ASSERT_TRUE(reaches(queued, "succeeded"));
  EXPECT_EQ(post(fake_glb(20 + distinct_++))->status, 202);  // room again
}

TEST_F(RoutesTest, FailedJobReportsItsErrorAndResultIs409WithIt) {
  fake_.outcome = FakeRunner::Outcome::fail_unprocessable;
  start();
  const std::string id = submit_ok();
  ASSERT_TRUE(reaches(id, "failed"));
  const json status = status_of(id);
  EXPECT_VALID("schemas/job_status.schema.json", status);
  EXPECT_EQ(status["error"].value("code", ""), "unprocessable");
  expect_error(client().Get(("/v1/jobs/" + id + "/result").c_str()), 409, "unprocessable");
  expect_error(client().Get(("/v1/jobs/" + id + "/metrics").c_str()), 409, "unprocessable");
}

TEST_F(RoutesTest, ThrowingRunnerFailsTheJobAsInternal) {
  fake_.outcome = FakeRunner::Outcome::throw_exception;
  start();
  const std::string id = submit_ok();
  ASSERT_TRUE(reaches(id, "failed"));
  EXPECT_EQ(status_of(id)["error"].value("code", ""), "internal");
  EXPECT_EQ(body_json(client().Get("/healthz")).value("status", ""), "ok");  // still serving
}

// The exception handler install_routes sets turns an escaping exception into a 500 JSON error.
TEST(RoutesExceptionTest, ExceptionInAHandlerIs500Json) {
  TempDir dir;
  auto store = JobStore::open(dir.path());
  ASSERT_TRUE(store);
  JobQueue queue({1, 4}, nullptr);
  RouteContext context{queue, *store, [](const JobRequest&, RunContext&) -> Result<JobResult> { return {}; }};
  httplib::Server http;
  // Registered first: install_routes ends with catch-all routes that would shadow it.
  http.Get("/boom", [](const httplib::Request&, httplib::Response&) { throw std::runtime_error("boom"); });
  install_routes(http, context);
  const int port = http.bind_to_any_port("127.0.0.1");
  ASSERT_GT(port, 0);
  std::thread serving([&] { http.listen_after_bind(); });
  httplib::Client client("127.0.0.1", port);
  auto res = client.Get("/boom");
  http.stop();
  serving.join();
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 500);
  const json body = json::parse(res->body, nullptr, false);
  EXPECT_TRUE(unfold::testing::validate_against("schemas/error.schema.json", body).empty()) << res->body;
  EXPECT_EQ(body["error"].value("code", ""), "internal");
}

}  // namespace
}  // namespace unfold::server::test
