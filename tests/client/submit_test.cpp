// `unfold submit` against a real unfold-server: results byte-identical to `unfold local` and across worker
// counts; failures exit non-zero with one line on stderr.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/corpus.h"
#include "support/server_process.h"

namespace unfold {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string stderr_text;
};

// Runs the client with the given arguments, capturing stderr.
Outcome run_cli(const std::string& args) {
  const fs::path err = fs::temp_directory_path() / ("unfold_cli_err_" + std::to_string(::getpid()));
  const std::string command = std::string("'") + UNFOLD_CLI + "' " + args + " --quiet 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  Outcome outcome;
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto bytes = corpus::read_file(err);
  outcome.stderr_text.assign(bytes.begin(), bytes.end());
  fs::remove(err);
  return outcome;
}

class SubmitTest : public testing::Test {
 protected:
  fs::path scratch_ = fs::temp_directory_path() / ("unfold_submit_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(scratch_); }
  void TearDown() override { fs::remove_all(scratch_); }

  // The result of `unfold submit` through a server with `workers` workers.
  std::vector<std::uint8_t> submit(const std::string& rel, int workers, int threads_per_job = 0) {
    const std::string tag = std::to_string(workers) + "_" + std::to_string(threads_per_job);
    testing_support::LocalServer server(UNFOLD_SERVER, (scratch_ / ("data" + tag)).string(),
                                        {"--workers", std::to_string(workers), "--threads-per-job",
                                         std::to_string(threads_per_job)});
    EXPECT_TRUE(server.started());
    const fs::path out = scratch_ / ("submit" + std::to_string(workers) + ".glb");
    const auto outcome = run_cli("submit '" + (*corpus::root() / rel).string() + "' -o '" + out.string() +
                                 "' --server " + server.url());
    EXPECT_EQ(outcome.exit_code, 0) << outcome.stderr_text;
    return corpus::read_file(out);
  }

  std::vector<std::uint8_t> local(const std::string& rel, const std::string& extra = "") {
    const fs::path out = scratch_ / "local.glb";
    const auto outcome =
        run_cli("local '" + (*corpus::root() / rel).string() + "' -o '" + out.string() + "' " + extra);
    EXPECT_EQ(outcome.exit_code, 0) << outcome.stderr_text;
    return corpus::read_file(out);
  }
};

TEST_F(SubmitTest, ServerResultEqualsLocalResultWhateverTheWorkers) {
  for (const std::string rel : {"assets/Duck.glb", "draco/CesiumMan_draco.glb"}) {
    if (!corpus::root() || !fs::exists(*corpus::root() / rel)) GTEST_SKIP() << rel << " not found";
    const auto expected = local(rel);
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(submit(rel, 1), expected) << rel;
    EXPECT_EQ(submit(rel, 2), expected) << rel;
  }
}

// Charts unfolded on several threads per job (server) or per file (local) give the same bytes as one thread.
TEST_F(SubmitTest, ResultIsTheSameWhateverTheThreadsPerJob) {
  for (const std::string rel : {"scans/spot.glb", "assets/Duck.glb"}) {
    if (!corpus::root() || !fs::exists(*corpus::root() / rel)) GTEST_SKIP() << rel << " not found";
    const auto expected = local(rel, "--threads 1");
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(local(rel, "--threads 3"), expected) << rel;
    EXPECT_EQ(submit(rel, 1, 1), expected) << rel;
    EXPECT_EQ(submit(rel, 1, 4), expected) << rel;
    EXPECT_EQ(submit(rel, 2, 2), expected) << rel;
  }
}

TEST_F(SubmitTest, GarbageFailsWithOneLine) {
  const fs::path garbage = scratch_ / "garbage.glb";
  std::ofstream(garbage) << "this is not a mesh";
  testing_support::LocalServer server(UNFOLD_SERVER, (scratch_ / "data").string());
  ASSERT_TRUE(server.started());
  for (const std::string& args : {"submit '" + garbage.string() + "' -o '" + (scratch_ / "x.glb").string() +
                                      "' --server " + server.url(),
                                  "local '" + garbage.string() + "' -o '" + (scratch_ / "y.glb").string() + "'"}) {
    const auto outcome = run_cli(args);
    EXPECT_EQ(outcome.exit_code, 1) << args;
    ASSERT_FALSE(outcome.stderr_text.empty()) << args;
    EXPECT_EQ(std::count(outcome.stderr_text.begin(), outcome.stderr_text.end(), '\n'), 1) << outcome.stderr_text;
    EXPECT_EQ(outcome.stderr_text.rfind("unfold: ", 0), 0u) << outcome.stderr_text;
  }
  EXPECT_FALSE(fs::exists(scratch_ / "x.glb"));
}

TEST_F(SubmitTest, UnreachableServerFailsWithOneLine) {
  if (!corpus::root()) GTEST_SKIP() << "no corpus";
  // Port 9 (discard) on loopback: nothing listens there in a test sandbox.
  const auto outcome = run_cli("submit '" + (*corpus::root() / "assets/Duck.glb").string() + "' -o '" +
                               (scratch_ / "z.glb").string() + "' --server http://127.0.0.1:9 --retries 0");
  EXPECT_EQ(outcome.exit_code, 1);
  EXPECT_NE(outcome.stderr_text.find("cannot reach"), std::string::npos) << outcome.stderr_text;
}

// `unfold submit` runs the unfold-submit beside it; a copy of `unfold` alone says so in one line.
TEST_F(SubmitTest, SubmitWithoutItsHelperFailsWithOneLine) {
  const fs::path alone = scratch_ / "alone";
  fs::create_directories(alone);
  fs::copy_file(UNFOLD_CLI, alone / "unfold");
  const fs::path err = scratch_ / "err.txt";
  const std::string command =
      "'" + (alone / "unfold").string() + "' submit in.glb -o out.glb 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const auto bytes = corpus::read_file(err);
  const std::string text(bytes.begin(), bytes.end());
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(text.rfind("unfold: ", 0), 0u) << text;
  EXPECT_NE(text.find((alone / "unfold-submit").string()), std::string::npos) << text;
}

TEST_F(SubmitTest, BatchOfTwoWithTwoJobsEqualsLocalBatch) {
  const std::vector<std::string> rels = {"assets/Duck.glb", "draco/CesiumMan_draco.glb"};
  for (const auto& rel : rels)
    if (!corpus::root() || !fs::exists(*corpus::root() / rel)) GTEST_SKIP() << rel << " not found";
  std::string inputs;
  for (const auto& rel : rels) inputs.append("'").append((*corpus::root() / rel).string()).append("' ");
  testing_support::LocalServer server(UNFOLD_SERVER, (scratch_ / "batch_data").string(), {"--workers", "2"});
  ASSERT_TRUE(server.started());
  const fs::path json_out = scratch_ / "batch.jsonl";
  const auto submitted = run_cli("submit " + inputs + "-o '" + (scratch_ / "remote").string() + "' --metrics '" +
                                 (scratch_ / "remote_m").string() + "' --jobs 2 --json --server " + server.url() +
                                 " >'" + json_out.string() + "'");
  ASSERT_EQ(submitted.exit_code, 0) << submitted.stderr_text;
  const auto local = run_cli("local " + inputs + "-o '" + (scratch_ / "local").string() + "' --jobs 2");
  ASSERT_EQ(local.exit_code, 0) << local.stderr_text;
  for (const std::string stem : {"Duck", "CesiumMan_draco"}) {
    const auto remote_bytes = corpus::read_file(scratch_ / "remote" / (stem + ".glb"));
    ASSERT_FALSE(remote_bytes.empty()) << stem;
    EXPECT_EQ(remote_bytes, corpus::read_file(scratch_ / "local" / (stem + ".glb"))) << stem;
    EXPECT_TRUE(fs::exists(scratch_ / "remote_m" / (stem + ".metrics.json"))) << stem;
  }
  // One JSON line per input, each succeeded with a job id and the metrics summary.
  const auto text = corpus::read_file(json_out);
  std::istringstream in(std::string(text.begin(), text.end()));
  std::set<std::string> inputs_seen;
  for (std::string line; std::getline(in, line);) {
    const auto object = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(object.is_object()) << line;
    EXPECT_EQ(object.value("state", ""), "succeeded") << line;
    EXPECT_EQ(object.value("job", "").size(), 32u) << line;
    EXPECT_TRUE(object.contains("summary") && object["summary"].is_object()) << line;
    inputs_seen.insert(object.value("input", ""));
  }
  EXPECT_EQ(inputs_seen.size(), 2u);
}

TEST_F(SubmitTest, AFullQueueIsWaitedOutByRetrying) {
  // One worker and room for one waiting job: most of six simultaneous uploads get 503 + Retry-After at
  // first; with enough retries every file still gets through.
  const std::vector<std::string> rels = {"assets/Duck.glb", "assets/Fox.glb", "scans/spot.glb",
                                         "draco/CesiumMan_draco.glb", "synthetic/strip_and_fan.glb",
                                         "synthetic/disc_with_holes.glb"};
  std::string inputs;
  for (const auto& rel : rels) {
    if (!corpus::root() || !fs::exists(*corpus::root() / rel)) GTEST_SKIP() << rel << " not found";
    inputs.append("'").append((*corpus::root() / rel).string()).append("' ");
  }
  testing_support::LocalServer server(UNFOLD_SERVER, (scratch_ / "busy_data").string(),
                                      {"--workers", "1", "--queue-size", "1"});
  ASSERT_TRUE(server.started());
  const auto outcome = run_cli("submit " + inputs + "-o '" + (scratch_ / "busy").string() +
                               "' --jobs 6 --retries 60 --server " + server.url());
  EXPECT_EQ(outcome.exit_code, 0) << outcome.stderr_text;
  EXPECT_TRUE(outcome.stderr_text.empty()) << outcome.stderr_text;
  for (const auto& rel : rels) {
    const fs::path out = scratch_ / "busy" / (fs::path(rel).stem().string() + ".glb");
    EXPECT_FALSE(corpus::read_file(out).empty()) << out;
  }
}

}  // namespace
}  // namespace unfold
