// The fallback chain of the quality gate: the method, LSCM where the method cannot unfold a chart at all, SLIM
// on charts a conformal method flipped, then splitting.
#include <gtest/gtest.h>

#include "pipeline/pipeline.h"
#include "support/corpus.h"

namespace unfold {
namespace {

nlohmann::json run_metrics(const std::string& rel, const MethodOptions& method) {
  auto bytes = corpus::read(rel);
  RunContext run;
  JobOptions options;
  options.method = method;
  JobRequest request{bytes, options, nullptr};
  auto result = run_job(request, run);
  EXPECT_TRUE(result) << result.error().message;
  return result ? result->metrics : nlohmann::json{};
}

// The triple torus is a mesh on which LSCM flips some charts: every such chart is either rescued whole by
// SLIM or split, and the output still has no flip and no overlap.
TEST(Fallback, FlippedChartsAreRescuedOrSplitAndNothingFlips) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/genus3_triple_torus.glb");
  const auto metrics = run_metrics("synthetic/genus3_triple_torus.glb", LscmOptions{});
  ASSERT_TRUE(metrics.contains("quality_gate"));
  const auto& gate = metrics.at("quality_gate");
  ASSERT_TRUE(gate.contains("fallback_slim"));
  EXPECT_GE(gate.at("fallback_slim").get<int>() + gate.at("split_flipped").get<int>(), 1);
  const auto& summary = metrics.at("summary");
  EXPECT_EQ(summary.at("flipped"), 0);
  EXPECT_EQ(summary.at("degenerate_uv"), 0);
  EXPECT_EQ(summary.at("overlapping_pairs"), 0);
  // Splits only add charts, a rescue adds none.
  EXPECT_GE(gate.at("charts_final").get<int>(), gate.at("charts_segmented").get<int>());
}

// KenneyCakeBirthday holds a needle triangle alone in its chart whose boundary tangents are parallel: bff cannot
// lay it out, LSCM can, and the job succeeds with it counted instead of failing.
TEST(Fallback, ChartsTheMethodCannotUnfoldGoToLscm) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyCakeBirthday.glb");
  const auto metrics = run_metrics("assets/KenneyCakeBirthday.glb", BffOptions{});
  ASSERT_TRUE(metrics.contains("quality_gate"));
  EXPECT_GE(metrics.at("quality_gate").at("fallback_lscm").get<int>(), 1);
  const auto& summary = metrics.at("summary");
  EXPECT_EQ(summary.at("flipped"), 0);
  EXPECT_EQ(summary.at("overlapping_pairs"), 0);
  // LSCM needs no fallback of its own.
  EXPECT_EQ(run_metrics("assets/KenneyCakeBirthday.glb", LscmOptions{}).at("quality_gate").at("fallback_lscm"), 0);
}

}  // namespace
}  // namespace unfold
