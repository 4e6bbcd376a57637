// The ASAP-ARAP hybrid against invariants that could fail: its energy never rises over the iterations, rigidity
// 0 keeps LSCM's angles, a large rigidity reaches ARAP's isometric distortion, the default setting sits in
// between (less area distortion than LSCM, less angle distortion than ARAP), no flip is ever introduced, and
// the result is deterministic.
#include "param/hybrid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "metrics/metrics.h"
#include "param/arap.h"
#include "param/lscm.h"
#include "param/param.h"
#include "support/fixtures.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

using test_meshes::area3;
using test_meshes::count_flipped;
using test_meshes::edge_length_error;
using test_meshes::jittered_plane;
using test_meshes::mean_abs_log_area_ratio;
using test_meshes::signed_area;
using test_meshes::to_chart;

ChartUv run_hybrid(const Chart& chart, HybridOptions options = {}) {
  RunContext run;
  auto uv = hybrid(chart, options, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

ChartUv run_lscm(const Chart& chart) {
  RunContext run;
  auto uv = lscm(chart, {}, run);
  EXPECT_TRUE(uv.has_value()) << (uv ? "" : uv.error().message);
  return uv ? *uv : ChartUv{};
}

double qc_mean(const Chart& chart, const ChartUv& uv) {
  return check_chart(chart.positions, chart.triangles, uv.uv).qc_mean;
}

TEST(Hybrid, EnergyDecreasesMonotonicallyForAFixedRigidity) {
  const Chart chart = to_chart(fixtures::hemisphere(12, 32));
  const ChartUv start = run_lscm(chart);
  for (const double rigidity : {0.1, 1.0, 10.0}) {
    RunContext run;
    std::vector<double> energies;
    auto uv = hybrid_from(chart, start.uv, {.rigidity = rigidity, .iterations = 30, .tolerance = 0.0}, run,
                          &energies);
    ASSERT_TRUE(uv) << uv.error().message;
    ASSERT_EQ(energies.size(), std::size_t(uv->iterations) + 1);
    ASSERT_GE(energies.size(), 10u) << "rigidity " << rigidity;
    for (std::size_t i = 1; i < energies.size(); ++i)
      EXPECT_LE(energies[i], energies[i - 1] * (1.0 + 1e-12)) << "rigidity " << rigidity << ", iteration " << i;
    EXPECT_LT(energies.back(), 0.99 * energies.front()) << "rigidity " << rigidity;  // the polish does work
    EXPECT_DOUBLE_EQ(uv->residual, energies.back());
  }
}

// Rigidity 0 only asks for similarities: from LSCM's start the angles must stay LSCM's, on a curved patch
// where ARAP changes them visibly.
TEST(Hybrid, ZeroRigidityKeepsTheConformalAngles) {
  const Chart chart = to_chart(fixtures::hemisphere(16, 40));
  const ChartUv conformal = run_lscm(chart);
  const ChartUv similar = run_hybrid(chart, {.rigidity = 0.0, .iterations = 20});
  RunContext run;
  auto rigid = arap(chart, {}, run);
  ASSERT_TRUE(rigid);
  const double lscm_qc = qc_mean(chart, conformal), hybrid_qc = qc_mean(chart, similar),
               arap_qc = qc_mean(chart, *rigid);
  std::printf("qc mean: lscm %.5f, hybrid(0) %.5f, arap %.5f\n", lscm_qc, hybrid_qc, arap_qc);
  EXPECT_GT(arap_qc - lscm_qc, 0.01);  // the patch is curved enough to tell the maps apart
  EXPECT_NEAR(hybrid_qc, lscm_qc, 0.02 * (arap_qc - lscm_qc));
}

TEST(Hybrid, LargeRigidityApproachesArapsIsometry) {
  const Chart chart = to_chart(fixtures::hemisphere(16, 40));
  RunContext run;
  auto rigid = arap(chart, {.iterations = 60, .tolerance = 0.0}, run);
  ASSERT_TRUE(rigid);
  const ChartUv near_rigid = run_hybrid(chart, {.rigidity = 1e4, .iterations = 60, .tolerance = 0.0});
  const double lscm_area = mean_abs_log_area_ratio(chart, run_lscm(chart).uv);
  const double arap_area = mean_abs_log_area_ratio(chart, rigid->uv);
  const double hybrid_area = mean_abs_log_area_ratio(chart, near_rigid.uv);
  std::printf("mean |ln area ratio|: lscm %.5f, arap %.5f, hybrid(1e4) %.5f\n", lscm_area, arap_area, hybrid_area);
  EXPECT_NEAR(hybrid_area, arap_area, 0.02 * (lscm_area - arap_area));
}

// The default setting trades between the two on both measures: its area distortion lies between ARAP's and
// LSCM's, and so does its angle distortion (the hemisphere is far from developable: the trade is visible).
TEST(Hybrid, DefaultSitsBetweenConformalAndIsometric) {
  const Chart chart = to_chart(fixtures::hemisphere(16, 40));
  const ChartUv conformal = run_lscm(chart);
  const ChartUv mixed = run_hybrid(chart);
  RunContext run;
  auto rigid = arap(chart, {}, run);
  ASSERT_TRUE(rigid);
  const double area = mean_abs_log_area_ratio(chart, mixed.uv);
  EXPECT_LT(area, 0.95 * mean_abs_log_area_ratio(chart, conformal.uv));
  EXPECT_GT(area, mean_abs_log_area_ratio(chart, rigid->uv));
  const double qc = qc_mean(chart, mixed);
  EXPECT_GT(qc, qc_mean(chart, conformal));
  EXPECT_LT(qc, qc_mean(chart, *rigid));
  EXPECT_EQ(count_flipped(chart, mixed.uv), 0);
}

TEST(Hybrid, PlanarPatchStaysRigid) {
  const Chart chart = to_chart(jittered_plane(20, 15));
  const ChartUv uv = run_hybrid(chart, {.preserve_area = false});
  EXPECT_LT(edge_length_error(chart, uv.uv), 1e-6);
}

// A start with a flipped triangle may keep it, but no iteration may add one: an iteration that would is undone.
TEST(Hybrid, NeverAddsFlips) {
  const Chart chart = to_chart(fixtures::hemisphere(10, 24));
  RunContext run;
  const ChartUv start = run_lscm(chart);
  for (const double rigidity : {0.1, 100.0}) {
    auto uv = hybrid_from(chart, start.uv, {.rigidity = rigidity, .iterations = 50, .tolerance = 0.0}, run);
    ASSERT_TRUE(uv) << uv.error().message;
    EXPECT_LE(count_flipped(chart, uv->uv), count_flipped(chart, start.uv));
  }
}

TEST(Hybrid, PreserveAreaMatches3DArea) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  const ChartUv uv = run_hybrid(chart);
  double a2 = 0.0, a3 = 0.0;
  for (const Triangle& t : chart.triangles) a2 += std::abs(signed_area(uv.uv, t)), a3 += area3(chart, t);
  EXPECT_NEAR(a2, a3, 1e-9 * a3);
}

TEST(Hybrid, IsDeterministic) {
  const Chart chart = to_chart(fixtures::hemisphere(10, 24));
  const ChartUv a = run_hybrid(chart), b = run_hybrid(chart);
  ASSERT_EQ(a.uv.size(), b.uv.size());
  for (std::size_t i = 0; i < a.uv.size(); ++i) EXPECT_EQ(a.uv[i], b.uv[i]);
  EXPECT_EQ(a.iterations, b.iterations);
}

// The gate's shorter polish picks an earlier iterate of the full polish instead of polishing again: it must be
// bit for bit what a polish with that many iterations returns, for every count up to the full one.
TEST(Hybrid, PrefixOfAFullPolishIsAShorterPolish) {
  const Chart chart = to_chart(fixtures::hemisphere(10, 24));
  const ChartUv start = run_lscm(chart);
  RunContext run;
  std::vector<double> energies;
  std::vector<std::vector<Eigen::Vector2d>> iterates;
  const HybridOptions full{.iterations = 8};
  auto polished = hybrid_from(chart, start.uv, full, run, &energies, &iterates);
  ASSERT_TRUE(polished) << polished.error().message;
  ASSERT_EQ(iterates.size(), 8u);
  ASSERT_EQ(energies.size(), 9u);
  for (int k = 0; k <= 8; ++k) {
    HybridOptions shorter = full;
    shorter.iterations = k;
    auto direct = hybrid_from(chart, start.uv, shorter, run);
    auto prefix = hybrid_prefix(chart, start.uv, energies, iterates, shorter);
    ASSERT_TRUE(direct && prefix) << k;
    EXPECT_EQ(prefix->iterations, direct->iterations) << k;
    EXPECT_EQ(prefix->residual, direct->residual) << k;
    ASSERT_EQ(prefix->uv.size(), direct->uv.size());
    for (std::size_t v = 0; v < direct->uv.size(); ++v) ASSERT_EQ(prefix->uv[v], direct->uv[v]) << k << " " << v;
  }
  EXPECT_NE(hybrid_prefix(chart, start.uv, energies, iterates, full)->uv, start.uv);
  energies.pop_back();  // inconsistent records are refused, not read past their end
  EXPECT_FALSE(hybrid_prefix(chart, start.uv, energies, iterates, full));
}

TEST(Hybrid, IsRegisteredByName) {
  auto method = method_from_name("hybrid");
  ASSERT_TRUE(method);
  EXPECT_TRUE(std::holds_alternative<HybridOptions>(*method));
  EXPECT_EQ(method_name(*method), "hybrid");
  EXPECT_FALSE(fixes_boundary(*method));
}

TEST(Hybrid, RejectsBadInput) {
  RunContext run;
  auto r = hybrid(Chart{}, {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
  const Chart chart = to_chart(fixtures::grid_plane(3, 3));
  for (const HybridOptions bad : {HybridOptions{.rigidity = -1.0}, HybridOptions{.iterations = -1},
                                  HybridOptions{.rigidity = std::numeric_limits<double>::quiet_NaN()}}) {
    r = hybrid(chart, bad, run);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::invalid_argument);
  }
  r = hybrid_from(chart, std::vector<Eigen::Vector2d>(2), {}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::invalid_argument);
}

TEST(Hybrid, HonoursCancellationInsideTheLoop) {
  const Chart chart = to_chart(fixtures::hemisphere(8, 20));
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  int calls = 0;
  RunContext run(cancel, [&](std::string_view stage, double) {
    if (stage == "hybrid" && ++calls == 2) cancel->store(true);
  });
  auto r = hybrid(chart, {.iterations = 50, .tolerance = 0.0}, run);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::cancelled);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace unfold
