// The fallback chain of the quality gate: the method, LSCM where the method cannot unfold a chart at all, SLIM
// on charts a conformal method flipped, then splitting.
#include <gtest/gtest.h>

#include <cmath>
#include <variant>

#include "pipeline/atlas_builder.h"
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

// Two needle triangles folded 46 degrees along their long edge: one chart, not planar, and its boundary's
// tangents are parallel to 1e-7, so bff cannot lay it out. LSCM can; the chart is counted, not lost.
TEST(Fallback, ChartsTheMethodCannotUnfoldGoToLscm) {
  const double width = 1e-7, fold = 0.8;
  TriangleMesh mesh;
  mesh.positions = {
      {0, 0, 0}, {1, 0, 0}, {0.5, width, 0}, {0.5, -width * std::cos(fold), width * std::sin(fold)}};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  for (const MethodOptions& method : {MethodOptions{BffOptions{}}, MethodOptions{LscmOptions{}}}) {
    JobOptions options;
    options.method = method;
    RunContext run;
    StageTimes times;
    auto unfolded = unfold_primitive(mesh, options, run, times);
    ASSERT_TRUE(unfolded) << unfolded.error().message;
    ASSERT_EQ(unfolded->charts.size(), 1u);
    EXPECT_EQ(unfolded->charts[0].chart.triangles.size(), 2u);
    EXPECT_EQ(unfolded->gate.planar, 0u);
    // bff falls back; LSCM needs no fallback of its own.
    EXPECT_EQ(unfolded->gate.fallback_lscm, std::holds_alternative<BffOptions>(method) ? 1u : 0u);
  }
}

// A needle triangle alone in its chart is planar: it is projected, whatever the method, and needs no
// fallback.
TEST(Fallback, PlanarChartsAreProjectedNotUnfolded) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyCakeBirthday.glb");
  const auto metrics = run_metrics("assets/KenneyCakeBirthday.glb", BffOptions{});
  ASSERT_TRUE(metrics.contains("quality_gate"));
  EXPECT_GE(metrics.at("quality_gate").at("planar").get<int>(), 1);
  EXPECT_EQ(metrics.at("quality_gate").at("fallback_lscm").get<int>(), 0);
  const auto& summary = metrics.at("summary");
  EXPECT_EQ(summary.at("flipped"), 0);
  EXPECT_EQ(summary.at("overlapping_pairs"), 0);
}

}  // namespace
}  // namespace unfold
