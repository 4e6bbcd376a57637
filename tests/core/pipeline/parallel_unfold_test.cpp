// Charts unfolded in parallel waves, and small primitives' atlases built at once (KenneyAlien's 18): the
// output bytes and the metrics (timings aside) are the same with no executor, and with pools of 1, 2 and 4
// threads, on corpus meshes whose charts the gate splits.
#include <cctype>
#include <cstdio>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pipeline/pipeline.h"
#include "pool/thread_pool.h"
#include "support/corpus.h"

namespace unfold {
namespace {

struct JobOutput {
  std::vector<std::uint8_t> output;
  nlohmann::json metrics;  //!< without the timings, which differ between any two runs
};

JobOutput run_with(const std::string& rel, Executor* executor) {
  auto bytes = corpus::read(rel);
  RunContext run;
  run.set_executor(executor);
  const auto dir = (*corpus::root() / rel).parent_path();
  JobRequest request{bytes, {}, [dir](std::string_view uri) -> Result<std::vector<std::uint8_t>> {
                       auto data = corpus::read_file(dir / std::string(uri));
                       if (data.empty()) return fail(Errc::malformed_input, "missing " + std::string(uri));
                       return data;
                     }};
  auto result = run_job(request, run);
  EXPECT_TRUE(result) << rel << ": " << (result ? "" : result.error().message);
  if (!result) return {};
  result->metrics["summary"].erase("timings");
  return {std::move(result->output), std::move(result->metrics)};
}

class ParallelUnfold : public testing::TestWithParam<std::string> {};

TEST_P(ParallelUnfold, SameBytesForAnyThreadCount) {
  UNFOLD_REQUIRE_CORPUS_FILE(GetParam());
  const JobOutput serial = run_with(GetParam(), nullptr);
  ASSERT_FALSE(serial.output.empty());
  const auto& gate = serial.metrics.at("quality_gate");
  std::printf("[ info     ] %s: %d charts segmented, %d final (%d split flipped, %d overlap, %d stretch)\n",
              GetParam().c_str(), gate.at("charts_segmented").get<int>(), gate.at("charts_final").get<int>(),
              gate.at("split_flipped").get<int>(), gate.at("split_overlap").get<int>(),
              gate.at("split_stretch").get<int>());
  for (std::size_t threads : {1u, 2u, 4u}) {
    ThreadPool pool(threads);
    const JobOutput parallel = run_with(GetParam(), &pool);
    EXPECT_TRUE(parallel.output == serial.output) << GetParam() << " with " << threads << " threads";
    EXPECT_EQ(parallel.metrics, serial.metrics) << GetParam() << " with " << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, ParallelUnfold,
                         testing::Values("assets/Duck.glb", "scans/spot.glb", "assets/CesiumMilkTruck.glb",
                                         "synthetic/torus_genus1.glb", "synthetic/disc_with_holes.glb",
                                         "assets/WaterBottle.glb", "scans/stanford_bunny.glb",
                                         "assets/KenneyAlien.glb"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

// The waves must actually split something on this set, or the test above would not exercise them.
TEST(ParallelUnfoldCoverage, SomeMeshNeedsMoreThanOneWave) {
  std::uint64_t splits = 0;
  for (const std::string rel : {"assets/Duck.glb", "scans/spot.glb", "synthetic/torus_genus1.glb"}) {
    if (!corpus::root() || !std::filesystem::exists(*corpus::root() / rel)) continue;
    const auto gate = run_with(rel, nullptr).metrics.at("quality_gate");
    splits += gate.at("charts_final").get<std::uint64_t>() - gate.at("charts_segmented").get<std::uint64_t>();
  }
  if (!corpus::root()) GTEST_SKIP() << "no corpus";
  EXPECT_GT(splits, 0u);
}

}  // namespace
}  // namespace unfold
