// Batch planning (output names), the outcome's JSON line, the thread fan-out, the retry delays and the
// batch progress label: the pure parts of the client.
#include "client/batch.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <set>
#include <thread>

#include "client/progress.h"
#include "client/retry.h"

namespace unfold::cli {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

Command batch_command(std::vector<std::string> inputs, std::string output, std::string metrics = {}) {
  Command command;
  command.mode = Mode::submit;
  command.inputs = std::move(inputs);
  command.output = std::move(output);
  command.metrics = std::move(metrics);
  return command;
}

TEST(PlanFiles, OneInputWritesExactlyTheNamedFiles) {
  auto files = plan_files(batch_command({"dir/duck.glb"}, "out/x.bin", "m.json"));
  ASSERT_TRUE(files) << files.error().message;
  ASSERT_EQ(files->size(), 1u);
  EXPECT_EQ((*files)[0].input, "dir/duck.glb");
  EXPECT_EQ((*files)[0].output, "out/x.bin");
  EXPECT_EQ((*files)[0].metrics, "m.json");
}

TEST(PlanFiles, SeveralInputsGoIntoTheOutputDirectoryByStem) {
  auto files = plan_files(batch_command({"a/duck.glb", "b/man.drc", "c.d/scene.gltf"}, "OUT", "MET"));
  ASSERT_TRUE(files) << files.error().message;
  ASSERT_EQ(files->size(), 3u);
  EXPECT_EQ((*files)[0].output, (fs::path("OUT") / "duck.glb").string());
  EXPECT_EQ((*files)[1].output, (fs::path("OUT") / "man.glb").string());
  EXPECT_EQ((*files)[2].output, (fs::path("OUT") / "scene.glb").string());
  EXPECT_EQ((*files)[0].metrics, (fs::path("MET") / "duck.metrics.json").string());
  EXPECT_EQ((*files)[2].metrics, (fs::path("MET") / "scene.metrics.json").string());
  for (std::size_t i = 0; i < files->size(); ++i) EXPECT_EQ((*files)[i].index, i);
}

TEST(PlanFiles, GltfFormatChangesTheExtensionAndNoMetricsMeansNone) {
  Command command = batch_command({"duck.glb", "box.glb"}, "OUT");
  command.options["format"] = "gltf";
  auto files = plan_files(command);
  ASSERT_TRUE(files);
  EXPECT_EQ((*files)[1].output, (fs::path("OUT") / "box.gltf").string());
  EXPECT_TRUE((*files)[0].metrics.empty());
}

TEST(PlanFiles, MetricsDirAppliesToOneInputToo) {
  Command command = batch_command({"in/duck.glb"}, "duck_uv.glb", "ignored.json");
  command.metrics_dir = "MD";
  auto files = plan_files(command);
  ASSERT_TRUE(files);
  EXPECT_EQ((*files)[0].output, "duck_uv.glb");
  EXPECT_EQ((*files)[0].metrics, (fs::path("MD") / "duck.metrics.json").string());
}

TEST(PlanFiles, TwoInputsWithTheSameStemAreRefused) {
  auto files = plan_files(batch_command({"a/duck.glb", "b/other.glb", "b/duck.gltf"}, "OUT"));
  ASSERT_FALSE(files);
  EXPECT_EQ(files.error().code, Errc::invalid_argument);
  EXPECT_NE(files.error().message.find("a/duck.glb"), std::string::npos) << files.error().message;
  EXPECT_NE(files.error().message.find("b/duck.gltf"), std::string::npos) << files.error().message;
}

TEST(PlanFiles, OutputDirectoriesAreCreated) {
  const fs::path root = fs::temp_directory_path() / ("unfold_plan_" + std::to_string(::getpid()));
  fs::remove_all(root);
  auto files =
      plan_files(batch_command({"x/a.glb", "y/b.glb"}, (root / "out").string(), (root / "m").string()));
  ASSERT_TRUE(files);
  ASSERT_TRUE(make_output_directories(*files));
  EXPECT_TRUE(fs::is_directory(root / "out"));
  EXPECT_TRUE(fs::is_directory(root / "m"));
  fs::remove_all(root);
}

TEST(OutcomeJson, HasTheDocumentedFields) {
  FileJob file{0, "in.glb", "out.glb", "m.json"};
  FileOutcome ok;
  ok.job_id = "0123456789abcdef0123456789abcdef";
  ok.state = "succeeded";
  ok.summary = {{"charts", 3}};
  const auto line = outcome_json(file, ok, true);
  EXPECT_EQ(line.at("input"), "in.glb");
  EXPECT_EQ(line.at("output"), "out.glb");
  EXPECT_EQ(line.at("metrics"), "m.json");
  EXPECT_EQ(line.at("job"), ok.job_id);
  EXPECT_EQ(line.at("state"), "succeeded");
  EXPECT_EQ(line.at("summary").at("charts"), 3);
  EXPECT_FALSE(line.contains("error"));
  std::vector<std::string> keys;
  for (auto it = line.begin(); it != line.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"input", "output", "metrics", "job", "state", "summary"}));

  FileOutcome bad;
  bad.error_code = "queue_full";
  bad.error_message = "HTTP 503: queue_full: busy";
  const auto failed = outcome_json(FileJob{1, "b.glb", "o/b.glb", ""}, bad, false);
  EXPECT_EQ(failed.at("state"), "failed");
  EXPECT_EQ(failed.at("error").at("code"), "queue_full");
  EXPECT_EQ(failed.at("error").at("message"), bad.error_message);
  EXPECT_FALSE(failed.contains("job"));
  EXPECT_FALSE(failed.contains("metrics"));
  EXPECT_FALSE(failed.contains("summary"));
  EXPECT_EQ(failure_line(FileJob{1, "b.glb", "o/b.glb", ""}, bad), "b.glb: HTTP 503: queue_full: busy");
}

TEST(RunBatch, EveryFileOnceOutcomesInInputOrderAtMostJobsAtATime) {
  std::vector<FileJob> files;
  for (std::size_t i = 0; i < 12; ++i) files.push_back(FileJob{i, std::to_string(i) + ".glb", "", ""});
  std::atomic<int> running{0}, peak{0};
  std::vector<std::size_t> done_order;
  auto outcomes = run_batch(
      files, 3,
      [&](const FileJob& file) {
        const int now = ++running;
        int seen = peak.load();
        while (now > seen && !peak.compare_exchange_weak(seen, now)) {
        }
        std::this_thread::sleep_for(milliseconds(5));
        --running;
        FileOutcome outcome;
        outcome.state = file.index % 4 == 0 ? "failed" : "succeeded";
        outcome.job_id = file.input;
        return outcome;
      },
      [&](const FileJob& file, const FileOutcome&) { done_order.push_back(file.index); });
  ASSERT_EQ(outcomes.size(), files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(outcomes[i].job_id, files[i].input);
    EXPECT_EQ(outcomes[i].succeeded(), i % 4 != 0);
  }
  EXPECT_LE(peak.load(), 3);
  EXPECT_EQ(std::set<std::size_t>(done_order.begin(), done_order.end()).size(), files.size());
}

TEST(RetryDelay, RetryAfterWinsAndIsClamped) {
  RetryPolicy policy;
  EXPECT_EQ(retry_delay(policy, 0, 2), milliseconds(2000));
  EXPECT_EQ(retry_delay(policy, 4, 0), milliseconds(0));
  EXPECT_EQ(retry_delay(policy, 0, 3600), policy.max_retry_after);
}

TEST(RetryDelay, BackoffDoublesWithBoundedDeterministicJitter) {
  RetryPolicy policy;
  policy.jitter_seed = 7;
  milliseconds base = policy.first_delay;
  for (int retry = 0; retry < 10; ++retry) {
    const milliseconds capped = std::min(base, policy.max_delay);
    const milliseconds delay = retry_delay(policy, retry, std::nullopt);
    EXPECT_GE(delay, capped) << retry;
    EXPECT_LE(delay, capped + capped / 4) << retry;
    EXPECT_EQ(delay, retry_delay(policy, retry, std::nullopt)) << "deterministic";
    base *= 2;
  }
  // Different seeds (files of a batch) do not all wait the same.
  std::set<long> delays;
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    policy.jitter_seed = seed;
    delays.insert(static_cast<long>(retry_delay(policy, 3, std::nullopt).count()));
  }
  EXPECT_GT(delays.size(), 1u);
}

TEST(RetryAfter, ParsesDelaySecondsOnly) {
  EXPECT_EQ(parse_retry_after("1"), 1);
  EXPECT_EQ(parse_retry_after(" 30 "), 30);
  EXPECT_EQ(parse_retry_after("0"), 0);
  EXPECT_FALSE(parse_retry_after(""));
  EXPECT_FALSE(parse_retry_after("-1"));
  EXPECT_FALSE(parse_retry_after("Wed, 21 Oct 2015 07:28:00 GMT"));
  EXPECT_FALSE(parse_retry_after("99999999999999"));
  EXPECT_TRUE(is_retryable_status(503));
  EXPECT_TRUE(is_retryable_status(502));
  EXPECT_FALSE(is_retryable_status(500));
  EXPECT_FALSE(is_retryable_status(401));
}

TEST(BatchProgressLabel, CountsFilesOnlyInBatches) {
  EXPECT_EQ(BatchProgress::label(0, 1, "segment"), "segment");
  EXPECT_EQ(BatchProgress::label(2, 5, "pack"), "2/5 files  pack");
}

}  // namespace
}  // namespace unfold::cli
