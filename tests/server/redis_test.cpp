// --redis with the real binaries: a redis-server of its own (skipped when not installed) and two
// unfold-server replicas on one data directory. A job accepted by one is served by the other, both do work,
// a replica killed with -9 mid-job has its job completed by the other, DELETE works from either replica,
// and nothing accepted is lost. Plus the URL parser and the start-up refusals.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

// clang-format off
#include "pipeline/job_options.h"
#include "server/config.h"
#include "server/redis_client.h"
#include "server/routes.h"
#include "harness.h"
#include "support/server_process.h"
// clang-format on

namespace unfold::server::test {
namespace {

using nlohmann::json;
using testing_support::LocalServer;
using testing_support::ServerProcess;

//! A port nothing listens on right now (bound to 0, read back, closed).
int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof address;
  int port = -1;
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    port = ntohs(address.sin_port);
  close(fd);
  return port;
}

//! The absolute path of a program on PATH, or "".
std::string which(const std::string& program) {
  std::string path;
  if (FILE* pipe = popen(("command -v " + program + " 2>/dev/null").c_str(), "r")) {
    char buffer[512];
    if (fgets(buffer, sizeof buffer, pipe)) path = buffer;
    pclose(pipe);
  }
  while (!path.empty() && (path.back() == '\n' || path.back() == ' ')) path.pop_back();
  return path;
}

//! A GLB of an n x n grid of quads (two triangles each) on a gentle wave, with float positions and u32
//! indices: large n makes a job that takes seconds.
std::string grid_glb(int n) {
  std::vector<float> positions;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = static_cast<float>(i) / n;
      const float y = static_cast<float>(j) / n;
      positions.insert(positions.end(), {x, y, 0.05f * x * x + 0.03f * y * y});
    }
  std::vector<std::uint32_t> indices;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i);
      const auto b = a + 1;
      const auto c = a + static_cast<std::uint32_t>(n + 1);
      const auto d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  std::string bin(reinterpret_cast<const char*>(indices.data()), indices.size() * 4);
  const std::size_t position_offset = bin.size();
  bin.append(reinterpret_cast<const char*>(positions.data()), positions.size() * 4);
  const std::size_t vertices = positions.size() / 3;
  const json gltf = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 1}}}, {"indices", 0}, {"mode", 4}}}}}}},
      {"buffers", {{{"byteLength", bin.size()}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", position_offset}, {"target", 34963}},
        {{"buffer", 0},
         {"byteOffset", position_offset},
         {"byteLength", bin.size() - position_offset},
         {"target", 34962}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}},
        {{"bufferView", 1},
         {"componentType", 5126},
         {"count", vertices},
         {"type", "VEC3"},
         {"min", {0.0, 0.0, 0.0}},
         {"max", {1.0, 1.0, 0.08}}}}},
  };
  std::string text = gltf.dump();
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string glb;
  const auto put = [&glb](std::uint32_t value) {
    for (int i = 0; i < 4; ++i) glb.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
  };
  glb += "glTF";
  put(2);
  put(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  put(static_cast<std::uint32_t>(text.size()));
  put(0x4E4F534A);  // JSON
  glb += text;
  put(static_cast<std::uint32_t>(bin.size()));
  put(0x004E4942);  // BIN
  glb += bin;
  return glb;
}

constexpr int kSmallGrid = 12;
//! One to a few seconds of work on one core (segmentation, unfolding and packing of ~200k triangles).
constexpr int kSlowGrid = 320;
//! Twice that: a job still running while a test starts a second replica and kills the first.
constexpr int kSlowerGrid = 450;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool finished(const std::string& state) {
  return state == "succeeded" || state == "failed" || state == "cancelled";
}

//! redis-server on 127.0.0.1:<free port>, no persistence, in its own temp dir; stopped at destruction.
class RedisProcess {
 public:
  explicit RedisProcess(const TempDir& dir) : binary_(which("redis-server")), dir_(dir.path()) {
    if (binary_.empty()) return;
    port_ = free_port();
    start();
  }
  ~RedisProcess() { stop(); }
  //! Starts it (again) on the same port; ready() says whether it answers.
  void start() {
    process_ = std::make_unique<ServerProcess>(
        binary_, std::vector<std::string>{"--port", std::to_string(port_), "--bind", "127.0.0.1", "--save",
                                          "", "--appendonly", "no", "--dir", dir_.string(), "--logfile",
                                          (dir_ / "redis.log").string()});
    ready_ = eventually([&] { return client() != nullptr; }, std::chrono::seconds(10));
  }
  //! SIGTERM, and the exit code.
  int stop() { return process_ ? process_->stop() : -1; }
  bool installed() const { return !binary_.empty(); }
  bool ready() const { return ready_; }
  std::string url() const { return "redis://127.0.0.1:" + std::to_string(port_); }
  //! A fresh connection, or null when Redis does not answer PING.
  std::unique_ptr<RedisClient> client() const {
    auto connected = RedisClient::connect(RedisUrl{"127.0.0.1", port_, 0}, {});
    if (!connected || !(*connected)->command({"PING"})) return nullptr;
    return std::move(*connected);
  }

 private:
  std::string binary_;
  std::filesystem::path dir_;
  std::unique_ptr<ServerProcess> process_;
  int port_ = -1;
  bool ready_ = false;
};

class RedisReplicasTest : public ::testing::Test {
 protected:
  void SetUp() override {
    redis_ = std::make_unique<RedisProcess>(redis_dir_);
    if (!redis_->installed()) GTEST_SKIP() << "redis-server is not installed (apt-get install redis-server)";
    ASSERT_TRUE(redis_->ready()) << "redis-server did not answer on " << redis_->url();
  }
  void TearDown() override {
    for (auto& replica : replicas_) {
      if (replica) {
        EXPECT_EQ(replica->process().stop(), 0);
      }
    }
    replicas_.clear();
  }

  //! Starts a replica on the shared data dir and Redis; its index.
  std::size_t start_replica(int workers = 1, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--redis", redis_->url(), "--workers", std::to_string(workers),
                                     "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    replicas_.push_back(std::make_unique<LocalServer>(UNFOLD_SERVER_BINARY, data_.path().string(), args));
    EXPECT_TRUE(replicas_.back()->started());
    return replicas_.size() - 1;
  }
  httplib::Client client(std::size_t replica) {
    httplib::Client client("127.0.0.1", replicas_.at(replica)->port());
    client.set_read_timeout(std::chrono::seconds(30));
    return client;
  }
  std::string submit(std::size_t replica, const std::string& body, const std::string& query = "") {
    auto res = client(replica).Post(("/v1/jobs" + query).c_str(), body, "model/gltf-binary");
    if (!res || res->status != 202) {
      ADD_FAILURE() << "POST failed: "
                    << (res ? std::to_string(res->status) + " " + res->body : "no response");
      return "";
    }
    return body_json(res).value("id", "");
  }
  json status(std::size_t replica, const std::string& id) {
    return body_json(client(replica).Get(("/v1/jobs/" + id).c_str()));
  }
  std::string state_of(std::size_t replica, const std::string& id) {
    const json document = status(replica, id);
    return document.is_object() ? document.value("state", "") : "";
  }
  bool wait_finished(std::size_t replica, const std::string& id, std::chrono::seconds limit) {
    return eventually([&] { return finished(state_of(replica, id)); }, limit);
  }
  //! unfold_jobs{state="succeeded"} of one replica's /metrics: the jobs it ran itself.
  int succeeded_here(std::size_t replica) {
    auto res = client(replica).Get("/metrics");
    if (!res) return -1;
    const std::string needle = "unfold_jobs{state=\"succeeded\"} ";
    const auto at = res->body.find(needle);
    return at == std::string::npos ? 0 : std::stoi(res->body.substr(at + needle.size()));
  }
  long long redis_integer(const std::vector<std::string>& command) {
    auto connection = redis_->client();
    if (!connection) return -1;
    auto reply = connection->command(command);
    return reply ? reply->integer : -1;
  }
  void kill_replica(std::size_t replica) {
    EXPECT_EQ(replicas_.at(replica)->process().stop(SIGKILL), 128 + SIGKILL);
    replicas_.at(replica).reset();
  }

  TempDir redis_dir_;
  TempDir data_;
  std::unique_ptr<RedisProcess> redis_;
  std::vector<std::unique_ptr<LocalServer>> replicas_;
};

TEST_F(RedisReplicasTest, AJobSubmittedToOneReplicaIsServedByTheOther) {
  const std::size_t a = start_replica();
  const std::size_t b = start_replica();
  const std::string body = grid_glb(kSmallGrid);
  const std::string id = submit(a, body);
  ASSERT_FALSE(id.empty());
  ASSERT_TRUE(wait_finished(b, id, std::chrono::seconds(60)));
  EXPECT_EQ(state_of(b, id), "succeeded") << status(b, id).dump();
  EXPECT_EQ(state_of(a, id), "succeeded");

  auto result = client(b).Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->body.substr(0, 4), "glTF");
  auto result_a = client(a).Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(result_a);
  EXPECT_EQ(result_a->body, result->body);
  const json metrics = body_json(client(b).Get(("/v1/jobs/" + id + "/metrics").c_str()));
  ASSERT_TRUE(metrics.is_object());
  EXPECT_EQ(metrics["summary"].value("triangles", 0), 2 * kSmallGrid * kSmallGrid) << metrics.dump();

  // Listed by both; the same request on the other replica replays the job.
  for (const std::size_t replica : {a, b}) {
    const json list = body_json(client(replica).Get("/v1/jobs"));
    ASSERT_TRUE(list.is_object());
    EXPECT_EQ(list.value("total", 0), 1);
    EXPECT_EQ(list["jobs"][0].value("id", ""), id);
  }
  auto replay = client(b).Post("/v1/jobs", body, "model/gltf-binary");
  ASSERT_TRUE(replay);
  EXPECT_EQ(replay->status, 200);
  EXPECT_EQ(replay->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(body_json(replay).value("id", ""), id);
  EXPECT_EQ(client(b).Get("/v1/jobs/0123456789abcdef0123456789abcdef")->status, 404);
  EXPECT_EQ(redis_integer({"LLEN", "unfold:queue"}), 0);
}

TEST_F(RedisReplicasTest, JobsSubmittedToABusyReplicaAreRunByBoth) {
  const std::size_t a = start_replica();
  const std::size_t b = start_replica();
  std::vector<std::string> ids;
  const std::string body = grid_glb(kSlowGrid / 2);
  for (int i = 0; i < 4; ++i) ids.push_back(submit(a, body, "?padding=" + std::to_string(2 + i)));
  for (const std::string& id : ids) {
    ASSERT_FALSE(id.empty());
    ASSERT_TRUE(wait_finished(a, id, std::chrono::seconds(180))) << id;
    EXPECT_EQ(state_of(b, id), "succeeded") << id;
  }
  const int on_a = succeeded_here(a);
  const int on_b = succeeded_here(b);
  std::cout << "[ replicas ] jobs run by A: " << on_a << ", by B: " << on_b << "\n";
  EXPECT_GE(on_a, 1);
  EXPECT_GE(on_b, 1);
  EXPECT_EQ(on_a + on_b, 4);
}

TEST_F(RedisReplicasTest, AReplicaKilledMidJobHasItsJobsCompletedByTheOther) {
  const std::size_t a = start_replica();
  const std::string running = submit(a, grid_glb(kSlowerGrid));
  ASSERT_TRUE(eventually([&] { return state_of(a, running) == "running"; }, std::chrono::seconds(30)));
  const std::string waiting = submit(a, grid_glb(kSlowGrid));  // A is busy: it waits in Redis
  ASSERT_FALSE(waiting.empty());
  const std::size_t b = start_replica();
  ASSERT_EQ(state_of(b, running), "running");  // still on A when A dies
  kill_replica(a);
  const auto killed = std::chrono::steady_clock::now();
  for (const std::string& id : {running, waiting}) {
    ASSERT_TRUE(wait_finished(b, id, std::chrono::seconds(240))) << id;
    std::cout << "[ takeover ] " << id << " done " << seconds_since(killed) << " s after the kill; ran "
              << status(b, id).value("started_at", "") << " .. " << status(b, id).value("finished_at", "")
              << "\n";
    EXPECT_EQ(state_of(b, id), "succeeded") << status(b, id).dump();
    auto result = client(b).Get(("/v1/jobs/" + id + "/result").c_str());
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 200);
  }
  EXPECT_EQ(succeeded_here(b), 2);  // B ran both: the one it took over and the waiting one
  EXPECT_EQ(redis_integer({"LLEN", "unfold:queue"}), 0);
  EXPECT_EQ(redis_integer({"SCARD", "unfold:replicas"}), 1);  // A was reaped
}

TEST_F(RedisReplicasTest, SigtermHandsTheRunningJobBackAndProgressIsSharedMeanwhile) {
  const std::size_t a = start_replica(1, {"--shutdown-grace-s", "0"});
  const std::string id = submit(a, grid_glb(kSlowerGrid));
  ASSERT_TRUE(eventually([&] { return state_of(a, id) == "running"; }, std::chrono::seconds(30)));
  const std::size_t b = start_replica();
  // B reads A's job from status.json, which A rewrites as its stage moves.
  ASSERT_TRUE(
      eventually([&] { return status(b, id).value("progress", 0.0) > 0.0; }, std::chrono::seconds(30)));
  if (state_of(b, id) != "running") GTEST_SKIP() << "the job finished before SIGTERM; nothing to hand over";
  // No grace: A interrupts the job, puts it back on the shared queue and deregisters before it exits 0.
  EXPECT_EQ(replicas_.at(a)->process().stop(SIGTERM), 0);
  replicas_.at(a).reset();
  EXPECT_EQ(redis_integer({"SCARD", "unfold:replicas"}), 1);
  ASSERT_TRUE(wait_finished(b, id, std::chrono::seconds(240)));
  EXPECT_EQ(state_of(b, id), "succeeded") << status(b, id).dump();
  EXPECT_EQ(succeeded_here(b), 1);
}

TEST_F(RedisReplicasTest, DeleteOnEitherReplicaCancelsWaitingAndRunningJobs) {
  const std::size_t a = start_replica();
  const std::size_t b = start_replica();
  const std::string body = grid_glb(kSlowGrid);
  const std::string first = submit(a, body);
  const std::string second = submit(a, body, "?padding=3");
  ASSERT_TRUE(eventually([&] { return state_of(b, first) == "running" && state_of(b, second) == "running"; },
                         std::chrono::seconds(30)));
  const std::string third = submit(a, body, "?padding=4");  // both replicas are busy: it waits
  ASSERT_FALSE(third.empty());
  auto waiting = client(b).Delete(("/v1/jobs/" + third).c_str());
  ASSERT_TRUE(waiting);
  EXPECT_EQ(waiting->status, 200);
  EXPECT_EQ(body_json(waiting).value("state", ""), "cancelled");
  EXPECT_EQ(state_of(a, third), "cancelled");

  for (const std::string& id : {first, second}) {  // each runs on one replica; cancel both through B
    auto res = client(b).Delete(("/v1/jobs/" + id).c_str());
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 200);
  }
  for (const std::string& id : {first, second}) {
    ASSERT_TRUE(wait_finished(a, id, std::chrono::seconds(60))) << id;
    EXPECT_EQ(state_of(a, id), "cancelled");
  }
  EXPECT_EQ(client(a).Delete("/v1/jobs/0123456789abcdef0123456789abcdef")->status, 404);
}

TEST_F(RedisReplicasTest, OldUnfinishedFoldersThatRedisDoesNotHoldAreQueuedAgain) {
  // As after a Redis restart without persistence: job folders that no Redis list names.
  auto store = JobStore::open(data_.path());
  ASSERT_TRUE(store);
  const std::string body = grid_glb(kSmallGrid);
  const std::span<const std::uint8_t> input(reinterpret_cast<const std::uint8_t*>(body.data()), body.size());
  const auto folder = [&](std::chrono::system_clock::time_point created) {
    JobStatus queued;
    queued.id = new_job_id();
    queued.created_at = created;
    EXPECT_TRUE(store->create(queued.id, input, to_json(JobOptions{}), status_document(queued)));
    return queued.id;
  };
  const std::string lost = folder(std::chrono::system_clock::now() - std::chrono::minutes(5));
  const std::string recent = folder(std::chrono::system_clock::now());  // may still be on its way to Redis
  const std::size_t a = start_replica();
  ASSERT_TRUE(wait_finished(a, lost, std::chrono::seconds(60)));
  EXPECT_EQ(state_of(a, lost), "succeeded") << status(a, lost).dump();
  EXPECT_EQ(state_of(a, recent), "queued");  // younger than the 60 s recovery age: left alone
  EXPECT_EQ(redis_integer({"LLEN", "unfold:queue"}), 0);
}

TEST_F(RedisReplicasTest, ARedisOutageIsA503AndTheReplicaReconnects) {
  const std::size_t a = start_replica();
  EXPECT_EQ(client(a).Get("/readyz")->status, 200);
  ASSERT_EQ(redis_->stop(), 0);
  ASSERT_TRUE(eventually([&] { return client(a).Get("/readyz")->status == 503; }));
  const std::string body = grid_glb(kSmallGrid);
  auto refused = client(a).Post("/v1/jobs", body, "model/gltf-binary");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_EQ(body_json(refused)["error"].value("code", ""), "unavailable");
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(body_json(client(a).Get("/v1/jobs")).value("total", -1), 0);  // a refused job leaves nothing

  redis_->start();  // empty: it kept nothing
  ASSERT_TRUE(redis_->ready());
  ASSERT_TRUE(eventually([&] { return client(a).Get("/readyz")->status == 200; }));
  const std::string id = submit(a, body);
  ASSERT_TRUE(wait_finished(a, id, std::chrono::seconds(60)));
  EXPECT_EQ(state_of(a, id), "succeeded");
  EXPECT_EQ(redis_integer({"SCARD", "unfold:replicas"}), 1);  // the heartbeat registered A again
}

TEST_F(RedisReplicasTest, IdenticalRequestsToBothReplicasAtOnceMakeOneJob) {
  const std::size_t a = start_replica();
  const std::size_t b = start_replica();
  const std::string body = grid_glb(kSmallGrid + 1);
  for (int round = 0; round < 3; ++round) {  // three different bodies, each posted to A and B at once
    const std::string query = "?padding=" + std::to_string(2 + round);
    std::string ids[2];
    std::thread to_b([&] {
      ids[1] =
          body_json(client(b).Post(("/v1/jobs" + query).c_str(), body, "model/gltf-binary")).value("id", "");
    });
    ids[0] =
        body_json(client(a).Post(("/v1/jobs" + query).c_str(), body, "model/gltf-binary")).value("id", "");
    to_b.join();
    EXPECT_FALSE(ids[0].empty());
    EXPECT_EQ(ids[0], ids[1]) << "round " << round;
  }
  // An Idempotency-Key used on A returns A's job on B, even with another body.
  auto keyed = client(a).Post("/v1/jobs", {{"Idempotency-Key", "build-42"}}, grid_glb(kSmallGrid + 3),
                              "model/gltf-binary");
  ASSERT_TRUE(keyed);
  const std::string keyed_id = body_json(keyed).value("id", "");
  auto again = client(b).Post("/v1/jobs", {{"Idempotency-Key", "build-42"}}, grid_glb(kSmallGrid + 2),
                              "model/gltf-binary");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->get_header_value("Idempotent-Replayed"), "true");
  EXPECT_EQ(body_json(again).value("id", ""), keyed_id);
  const json list = body_json(client(b).Get("/v1/jobs"));
  EXPECT_EQ(list.value("total", 0), 4);  // no folder left behind by the requests that lost
  for (const auto& job : list["jobs"])
    EXPECT_TRUE(wait_finished(b, job.value("id", ""), std::chrono::seconds(60)));
}

TEST_F(RedisReplicasTest, TheClientIsBinarySafeAndReportsRedisErrors) {
  auto connection = redis_->client();
  ASSERT_TRUE(connection);
  const std::string value("a\0b\r\nc", 7);
  auto set = connection->command({"SET", "unfold-test:binary", value});
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(set->text, "OK");
  auto got = connection->command({"GET", "unfold-test:binary"});
  ASSERT_TRUE(got);
  EXPECT_EQ(got->text, value);
  EXPECT_TRUE(connection->command({"GET", "unfold-test:none"})->is_nil());
  ASSERT_TRUE(connection->command({"RPUSH", "unfold-test:list", "x", "y"}));
  auto range = connection->command({"LRANGE", "unfold-test:list", "0", "-1"});
  ASSERT_TRUE(range);
  ASSERT_EQ(range->elements.size(), 2u);
  EXPECT_EQ(range->elements[1].text, "y");
  auto wrong = connection->command({"INCR", "unfold-test:list"});  // WRONGTYPE
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().message.rfind("redis: INCR: WRONGTYPE", 0), 0u) << wrong.error().message;
  EXPECT_EQ(connection->command({"INCR", "unfold-test:n"})->integer, 1);  // usable after an error reply
  auto other_db = RedisClient::connect(*parse_redis_url(redis_->url() + "/3"), {});
  ASSERT_TRUE(other_db);
  EXPECT_TRUE((*other_db)->command({"GET", "unfold-test:binary"})->is_nil());  // SELECTed db 3
}

TEST(RedisUrl, ParsesHostPortAndDatabase) {
  auto plain = parse_redis_url("redis://cache");
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->host, "cache");
  EXPECT_EQ(plain->port, 6379);
  EXPECT_EQ(plain->db, 0);
  auto full = parse_redis_url("redis://10.1.2.3:7000/5");
  ASSERT_TRUE(full) << full.error().message;
  EXPECT_EQ(full->host, "10.1.2.3");
  EXPECT_EQ(full->port, 7000);
  EXPECT_EQ(full->db, 5);
  auto v6 = parse_redis_url("redis://[::1]:6380");
  ASSERT_TRUE(v6) << v6.error().message;
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 6380);
  for (const char* bad :
       {"cache:6379", "http://cache", "redis://", "redis://:6379", "redis://h:0", "redis://h:70000",
        "redis://h:x", "redis://h:", "redis://h/db", "redis://u:p@h", "redis://[::1"}) {
    auto parsed = parse_redis_url(bad);
    EXPECT_FALSE(parsed) << bad;
    if (!parsed) {
      EXPECT_EQ(parsed.error().message.rfind("--redis: ", 0), 0u) << parsed.error().message;
    }
  }
}

TEST(RedisUrl, TheFlagAndItsVariableAreValidated) {
  const std::vector<std::string_view> bad = {"--redis", "http://cache:6379"};
  auto flag = parse_command_line(bad);
  ASSERT_FALSE(flag);
  EXPECT_NE(flag.error().message.find("--redis"), std::string::npos) << flag.error().message;
  const auto env = [](std::string_view name) -> std::optional<std::string> {
    if (name == "UNFOLD_REDIS") return "redis://cache:99999";
    return std::nullopt;
  };
  auto variable = parse_command_line({}, env);
  ASSERT_FALSE(variable);
  EXPECT_EQ(variable.error().message.rfind("UNFOLD_REDIS: ", 0), 0u) << variable.error().message;
  const auto valid_env = [](std::string_view name) -> std::optional<std::string> {
    if (name == "UNFOLD_REDIS") return "redis://from-env";
    return std::nullopt;
  };
  EXPECT_EQ(parse_command_line({}, valid_env)->config.redis_url, "redis://from-env");
  const std::vector<std::string_view> good = {"--redis", "redis://cache:6380/2"};
  auto wins = parse_command_line(good, valid_env);  // the flag wins over the variable
  ASSERT_TRUE(wins) << wins.error().message;
  EXPECT_EQ(wins->config.redis_url, "redis://cache:6380/2");
}

TEST(RedisStartup, ABadUrlOrAnUnreachableRedisFailsTheStart) {
  TempDir dir;
  ServerProcess bad_url(UNFOLD_SERVER_BINARY,
                        {"--port", "0", "--data-dir", dir.path().string(), "--redis", "localhost:6379"});
  EXPECT_EQ(bad_url.read_all().find("listening"), std::string::npos);
  EXPECT_EQ(bad_url.wait(), 2);  // a usage error
  ServerProcess unreachable(UNFOLD_SERVER_BINARY,
                            {"--port", "0", "--data-dir", dir.path().string(), "--redis",
                             "redis://127.0.0.1:" + std::to_string(free_port())});
  EXPECT_EQ(unreachable.read_all().find("listening"), std::string::npos);
  EXPECT_EQ(unreachable.wait(), 1);
}

}  // namespace
}  // namespace unfold::server::test
