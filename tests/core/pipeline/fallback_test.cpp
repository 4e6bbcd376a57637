// The fallback chain of the quality gate: LSCM, then SLIM on charts LSCM flipped, then splitting.
#include <gtest/gtest.h>

#include "pipeline/pipeline.h"
#include "support/corpus.h"

namespace unfold {
namespace {

nlohmann::json run_metrics(const std::string& rel) {
  auto bytes = corpus::read(rel);
  RunContext run;
  JobRequest request{bytes, JobOptions{}, nullptr};
  auto result = run_job(request, run);
  EXPECT_TRUE(result) << result.error().message;
  return result ? result->metrics : nlohmann::json{};
}

// The triple torus is a mesh on which LSCM flips some charts: every such chart is either rescued whole by
// SLIM or split, and the output still has no flip and no overlap.
TEST(Fallback, FlippedChartsAreRescuedOrSplitAndNothingFlips) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/genus3_triple_torus.glb");
  const auto metrics = run_metrics("synthetic/genus3_triple_torus.glb");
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

}  // namespace
}  // namespace unfold
