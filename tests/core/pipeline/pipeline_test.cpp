#include "pipeline/pipeline.h"

#include <gtest/gtest.h>

#include "support/corpus.h"

namespace unfold {
namespace {

Result<JobResult> run_file(const std::string& rel, const JobOptions& options = {}) {
  auto bytes = corpus::read(rel);
  RunContext run;
  const auto dir = (*corpus::root() / rel).parent_path();
  JobRequest request{bytes, options, [dir](std::string_view uri) -> Result<std::vector<std::uint8_t>> {
                       auto data = corpus::read_file(dir / std::string(uri));
                       if (data.empty()) return fail(Errc::malformed_input, "missing " + std::string(uri));
                       return data;
                     }};
  return run_job(request, run);
}

class PipelineOnCorpus : public testing::TestWithParam<std::string> {};

// The invariants every job must hold: output re-reads with the same triangles, no flips, no overlaps, all UVs
// in the unit square, and the metrics document is complete.
TEST_P(PipelineOnCorpus, ProducesAValidAtlas) {
  UNFOLD_REQUIRE_CORPUS_FILE(GetParam());
  auto result = run_file(GetParam());
  ASSERT_TRUE(result) << result.error().message;
  const auto& summary = result->metrics.at("summary");
  EXPECT_EQ(summary.at("flipped"), 0);
  EXPECT_EQ(summary.at("overlapping_pairs"), 0);
  EXPECT_DOUBLE_EQ(summary.at("fraction_inside").get<double>(), 1.0);
  EXPECT_GT(summary.at("packing_efficiency").get<double>(), 0.1);
  EXPECT_GE(summary.at("charts").get<int>(), 1);
  for (const char* stage : {"import", "segment", "unfold", "pack", "export", "metrics", "total"})
    EXPECT_TRUE(summary.at("timings").contains(stage)) << stage;

  auto original = read_scene(corpus::read(GetParam()), {});
  auto output = read_scene(result->output, {});
  ASSERT_TRUE(output) << output.error().message;
  if (original) {  // .gltf with external files needs a resolver; counts come from the metrics then
    ASSERT_EQ(output->primitives.size(), original->primitives.size());
    for (std::size_t p = 0; p < output->primitives.size(); ++p) {
      EXPECT_EQ(output->primitives[p].mesh_data.triangles.size(), original->primitives[p].mesh_data.triangles.size());
      EXPECT_EQ(output->primitives[p].uv_sets, original->primitives[p].uv_sets + 1);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, PipelineOnCorpus,
                         testing::Values("assets/Duck.glb", "assets/SimpleSkin.gltf", "assets/AnimatedMorphCube.glb",
                                         "assets/KenneyAlien.glb", "assets/CesiumMilkTruck.glb",
                                         "draco/Box_Draco.glb", "draco/car.drc", "scans/spot_head_open.glb",
                                         "synthetic/sphere_genus0.glb", "synthetic/torus_genus1.glb",
                                         "synthetic/nonmanifold_edges.glb", "synthetic/nonmanifold_vertex_cones.glb",
                                         "synthetic/degenerate_and_duplicates.glb", "synthetic/moebius_strip.glb",
                                         "synthetic/inconsistent_winding.glb", "synthetic/strip_and_fan.glb",
                                         "synthetic/mixed_modes.glb", "synthetic/unindexed_soup.glb"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(Pipeline, SameInputSameBytes) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  auto first = run_file("assets/Duck.glb");
  auto second = run_file("assets/Duck.glb");
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->output, second->output);
}

TEST(Pipeline, GarbageIsAnErrorNotACrash) {
  const std::vector<std::uint8_t> garbage = {'n', 'o', 't', ' ', 'a', ' ', 'm', 'e', 's', 'h'};
  RunContext run;
  auto result = run_job({garbage, {}, {}}, run);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().code, Errc::internal);
}

TEST(Pipeline, CancelledBeforeStartStops) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  auto bytes = corpus::read("assets/Duck.glb");
  RunContext run;
  run.cancel();
  auto result = run_job({bytes, {}, {}}, run);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, Errc::cancelled);
}

TEST(Pipeline, ReportsProgressThroughTheStages) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/Duck.glb");
  auto bytes = corpus::read("assets/Duck.glb");
  std::vector<std::string> stages;
  RunContext run(nullptr, [&](std::string_view stage, double) {
    if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
  });
  ASSERT_TRUE(run_job({bytes, {}, {}}, run));
  const std::vector<std::string> expected = {"import", "unfold", "export", "metrics"};
  for (const auto& stage : expected)
    EXPECT_NE(std::find(stages.begin(), stages.end(), stage), stages.end()) << stage;
}

}  // namespace
}  // namespace unfold
