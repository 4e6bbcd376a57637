// Shared atlases and fixed texel density end to end: `atlas: file` with `texels_per_unit` on a corpus file
// whose nodes scale its meshes differently (KenneyAlien: 0.8584, 0.26 and 1) keeps one world-space density
// across every chart (CV <= 0.02) and spills onto several pages when the density requires it; options parse.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "pipeline/job_options.h"
#include "pipeline/pipeline.h"
#include "support/corpus.h"

namespace unfold {
namespace {

using nlohmann::json;

Result<JobResult> run(const std::vector<std::uint8_t>& bytes, const json& options) {
  auto parsed = parse_job_options(options);
  if (!parsed) return std::unexpected(parsed.error());
  JobRequest request;
  request.input = bytes;
  request.options = *parsed;
  RunContext context;
  return run_job(request, context);
}

TEST(SharedAtlas, FileAtlasAtFixedDensitySpillsOntoPagesWithOneDensity) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyAlien.glb");
  const auto bytes = corpus::read("assets/KenneyAlien.glb");
  // The density that fills one page, then twice that: about four pages' worth of charts.
  const auto fill = run(bytes, {{"atlas", "file"}, {"resolution", 512}});
  ASSERT_TRUE(fill.has_value()) << fill.error().message;
  ASSERT_EQ(fill->metrics["atlases"].size(), 1u);
  const double one_page = fill->metrics["atlases"][0]["texels_per_unit"];
  EXPECT_EQ(fill->metrics["atlases"][0]["pages"], 1);
  const double density = 2.0 * one_page;
  const auto result = run(bytes, {{"atlas", "file"}, {"resolution", 512}, {"texels_per_unit", density}});
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const json& atlas = result->metrics["atlases"][0];
  std::printf("  one page at %.2f texels/unit; at %.2f: pages %d, chart CV %.5f, coverage %.3f, gutter %s\n", one_page,
              density, atlas["pages"].get<int>(), atlas["texel_density_cv"].get<double>(),
              atlas["coverage"].get<double>(), atlas["gutter_texels"].dump().c_str());
  EXPECT_GE(atlas["pages"].get<int>(), 2);
  EXPECT_LE(atlas["texel_density_cv"].get<double>(), 0.02);
  EXPECT_EQ(result->metrics["summary"]["charts_scaled_down"], 0);
  EXPECT_EQ(atlas["overlapping_pairs"], 0);
  EXPECT_GE(atlas["gutter_texels"].get<double>(), 2.0);
  EXPECT_EQ(atlas["primitives"].size(), result->metrics["primitives"].size());
  // Every chart at the requested world density (float32 UVs: within rounding), on an existing page.
  std::set<int> pages;
  for (const auto& c : atlas["charts_detail"]) {
    if (c["area_3d"].get<double>() <= 0) continue;
    EXPECT_NEAR(c["texels_per_unit"].get<double>(), density, 0.01 * density);
    pages.insert(c["page"].get<int>());
  }
  EXPECT_EQ(static_cast<int>(pages.size()), atlas["pages"].get<int>());
}

TEST(SharedAtlas, SeparatePagesKeepEveryUvInTheUnitSquare) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyAlien.glb");
  const auto bytes = corpus::read("assets/KenneyAlien.glb");
  const json options = {{"atlas", "file"}, {"resolution", 256}, {"texels_per_unit", 400.0}, {"pages", "separate"}};
  const auto a = run(bytes, options);
  ASSERT_TRUE(a.has_value()) << a.error().message;
  EXPECT_GE(a->metrics["atlases"][0]["pages"].get<int>(), 2);
  for (const auto& p : a->metrics["primitives"]) EXPECT_EQ(p["fraction_inside"], 1.0);
  EXPECT_LE(a->metrics["atlases"][0]["texel_density_cv"].get<double>(), 0.02);
  const auto b = run(bytes, options);  // deterministic, bytes and figures
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(a->output, b->output);
  EXPECT_EQ(a->metrics["atlases"][0]["charts_detail"], b->metrics["atlases"][0]["charts_detail"]);
}

TEST(SharedAtlas, UdimPagesShiftU) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyAlien.glb");
  const auto bytes = corpus::read("assets/KenneyAlien.glb");
  const auto r = run(bytes, {{"atlas", "file"}, {"resolution", 256}, {"texels_per_unit", 400.0}});
  ASSERT_TRUE(r.has_value()) << r.error().message;
  // Charts on pages > 0 lie in u >= 1: some UVs leave the unit square exactly when there are several pages.
  double inside = 0;
  for (const auto& p : r->metrics["primitives"]) inside += p["fraction_inside"].get<double>();
  EXPECT_GE(r->metrics["atlases"][0]["pages"].get<int>(), 2);
  EXPECT_LT(inside, static_cast<double>(r->metrics["primitives"].size()));
}

TEST(SharedAtlas, OptionsParseAndRoundTrip) {
  auto o = parse_job_options(json{{"texels_per_unit", 64.5}, {"pages", "separate"}, {"atlas", "mesh"}});
  ASSERT_TRUE(o.has_value()) << o.error().message;
  EXPECT_EQ(o->pack.texels_per_unit, 64.5);
  EXPECT_EQ(o->pack.pages, PageLayout::separate);
  EXPECT_EQ(o->atlas, AtlasScope::mesh);
  const json j = to_json(*o);
  EXPECT_EQ(j["texels_per_unit"], 64.5);
  EXPECT_EQ(j["pages"], "separate");
  EXPECT_EQ(j["atlas"], "mesh");
  auto again = parse_job_options(j);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(to_json(*again), j);
  EXPECT_FALSE(to_json(JobOptions{}).contains("texels_per_unit"));
  EXPECT_EQ(to_json(JobOptions{})["atlas"], "primitive");
  for (const json& bad : {json{{"texels_per_unit", 0}}, json{{"texels_per_unit", -3}}, json{{"texels_per_unit", "x"}},
                          json{{"pages", "tiles"}}, json{{"atlas", "scene"}}})
    EXPECT_FALSE(parse_job_options(bad).has_value()) << bad.dump();
  auto pairs = parse_job_options(std::map<std::string, std::string>{{"texels_per_unit", "12.5"}, {"atlas", "file"}});
  ASSERT_TRUE(pairs.has_value()) << pairs.error().message;
  EXPECT_EQ(pairs->pack.texels_per_unit, 12.5);
  EXPECT_EQ(pairs->atlas, AtlasScope::file);
}

}  // namespace
}  // namespace unfold
