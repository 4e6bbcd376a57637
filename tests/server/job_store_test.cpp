// The on-disk spool and job ids.
#include "server/job_store.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "harness.h"

namespace unfold::server {
namespace {

TEST(JobIds, AreThirtyTwoHexDigitsAndDistinct) {
  std::set<std::string> ids;
  for (int i = 0; i < 200; ++i) {
    const std::string id = new_job_id();
    EXPECT_TRUE(is_valid_job_id(id)) << id;
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 200u);
  for (const char* bad : {"", "0123456789abcdef0123456789abcde", "0123456789abcdef0123456789abcdef0",
                          "0123456789ABCDEF0123456789abcdef", "../3456789abcdef0123456789abcdef",
                          "0123456789abcdef0123456789abcde/"})
    EXPECT_FALSE(is_valid_job_id(bad)) << bad;
}

TEST(JobStore, CreatesTheJobFolderAndReadsItBack) {
  test::TempDir dir;
  auto store = JobStore::open(dir.path() / "nested" / "data");
  ASSERT_TRUE(store) << store.error().message;
  const std::string id = new_job_id();
  const std::vector<std::uint8_t> input = {'g', 'l', 'T', 'F', 0, 1, 2, 255};
  ASSERT_TRUE(store->create(id, input, {{"resolution", 64}}, {{"state", "queued"}}));
  EXPECT_EQ(*store->read_input(id), input);
  EXPECT_EQ(store->read_status(id)->value("state", ""), "queued");
  EXPECT_FALSE(store->create(id, input, {}, {}));  // a folder is never reused

  ASSERT_TRUE(store->write_status(id, {{"state", "running"}}));
  EXPECT_EQ(store->read_status(id)->value("state", ""), "running");
  EXPECT_FALSE(store->read_result(id));  // nothing yet
  const std::vector<std::uint8_t> output = {'{', '}'};
  ASSERT_TRUE(store->write_result(id, "result.gltf", output, {{"charts", 3}}));
  auto result = store->read_result(id);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->name, "result.gltf");
  EXPECT_EQ(result->bytes, "{}");
  EXPECT_EQ(store->read_metrics(id)->value("charts", 0), 3);
  for (const char* name : {"input.bin", "options.json", "status.json", "result.gltf", "metrics.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "nested" / "data" / id / name)) << name;
  EXPECT_FALSE(store->write_result(id, "../escape.glb", output, {}));

  store->remove(id);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "nested" / "data" / id));
}

TEST(JobStore, RefusesIdsThatAreNotIds) {
  test::TempDir dir;
  auto store = JobStore::open(dir.path());
  ASSERT_TRUE(store);
  for (const char* bad : {"..", "../x", "abc", ""}) {
    EXPECT_FALSE(store->create(bad, {}, {}, {})) << bad;
    EXPECT_FALSE(store->write_status(bad, {})) << bad;
    EXPECT_FALSE(store->read_input(bad)) << bad;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(JobStore, ListsJobFoldersAndKeepsTheRequestIdentity) {
  test::TempDir dir;
  auto store = JobStore::open(dir.path());
  ASSERT_TRUE(store);
  const std::string a = new_job_id();
  const std::string b = new_job_id();
  const std::vector<std::uint8_t> input = {1, 2, 3};
  const nlohmann::json request = {{"content_hash", "abc"}, {"idempotency_key", "k"}};
  ASSERT_TRUE(store->create(a, input, {{"o", 1}}, {{"s", 1}}, request));
  ASSERT_TRUE(store->create(b, input, {{"o", 2}}, {{"s", 2}}));
  std::filesystem::create_directories(dir.path() / "not-a-job");
  std::vector<std::string> expected = {a, b};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(store->job_ids(), expected);
  EXPECT_EQ(*store->read_request(a), request);
  EXPECT_EQ(*store->read_request(b), nlohmann::json::object());
  EXPECT_EQ(*store->read_options(b), (nlohmann::json{{"o", 2}}));
}

}  // namespace
}  // namespace unfold::server
