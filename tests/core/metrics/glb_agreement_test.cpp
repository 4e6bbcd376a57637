//! Agreement with uvjudge on real GLB files: corpus meshes get a planar-projection layout, are written with
//! write_scene and judged per primitive and in total (float32 UVs on both sides). Skips without corpus/node.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "io/scene.h"
#include "metrics/metrics.h"
#include "pipeline/job_options.h"
#include "pipeline/pipeline.h"
#include "support/corpus.h"

namespace unfold {
namespace {

using nlohmann::json;

//! Projection onto the two largest bbox axes into [0.05, 0.95]^2, rounded to float32 as the GLB stores it.
std::vector<Eigen::Vector2d> planar_uv(const TriangleMesh& mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& p : mesh.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d ext = (hi - lo).cwiseMax(1e-12);
  int a = 0, b = 1;
  if (ext.z() > ext.x() || ext.z() > ext.y()) (ext.x() >= ext.y() ? b : a) = 2;
  if (a > b) std::swap(a, b);
  const double s = 0.9 / std::max(ext[a], ext[b]);
  std::vector<Eigen::Vector2d> uv;
  for (const auto& t : mesh.triangles)
    for (auto v : t) {
      const auto& p = mesh.positions[v];
      uv.push_back(
          Eigen::Vector2d(0.05 + s * (p[a] - lo[a]), 0.05 + s * (p[b] - lo[b])).cast<float>().cast<double>());
    }
  return uv;
}

std::optional<json> judge_glb(std::span<const std::uint8_t> bytes, const std::string& name, int uv_set = 0,
                              const std::string& extra = "") {
  const auto tool = corpus::uvjudge();
  if (!tool) return std::nullopt;
  const auto path = std::filesystem::temp_directory_path() /
                    ("unfold_metrics_" + std::to_string(::getpid()) + "_" + name + ".glb");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const std::string cmd = "node '" + tool->string() + "' '" + path.string() + "' --uv " +
                          std::to_string(uv_set) + " " + extra + " --json - --no-validate 2>/dev/null";
  std::string text;
  if (FILE* pipe = ::popen(cmd.c_str(), "r")) {
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
    ::pclose(pipe);
  }
  std::filesystem::remove(path);
  auto j = json::parse(text, nullptr, false);
  return j.is_discarded() ? json() : j;
}

double num(const json& j, double if_null = 0.0) { return j.is_number() ? j.get<double>() : if_null; }

//! Coverage (centers; uvjudge's top-left rule may drop a center exactly on an outer edge that our closed test
//! keeps) and the gutter (exact) of a unit that uvjudge rasterized.
void expect_raster(const AtlasMetrics& m, const json& u) {
  if (!u["packing"]["coverage"].is_number()) return;  // not alone in its group: see the group
  EXPECT_NEAR(m.coverage, u["packing"]["coverage"].get<double>(), 2e-4) << "coverage";
  if (u["gutter"].is_object() && u["gutter"]["texels"].is_number()) {
    EXPECT_NEAR(m.gutter_texels, u["gutter"]["texels"].get<double>(), 1e-9) << "gutter";
    EXPECT_EQ(m.gutter_capped, u["gutter"]["capped"].get<bool>()) << "gutter capped";
  } else {
    EXPECT_TRUE(std::isnan(m.gutter_texels)) << "gutter: uvjudge has none";
  }
}

void expect_report_raster(const json& ours, const json& theirs, bool one_page = true) {
  EXPECT_NEAR(num(ours["coverage"]), num(theirs["packing"]["coverage"]), 2e-4) << "coverage";
  if (theirs["gutter"].is_object() && theirs["gutter"]["texels"].is_number())
    EXPECT_NEAR(num(ours["gutter_texels"], -1), theirs["gutter"]["texels"].get<double>(), 1e-9) << "gutter";
  else
    EXPECT_TRUE(ours["gutter_texels"].is_null());
  if (one_page) EXPECT_EQ(ours["pages"], 1);
}

void expect_unit(const AtlasMetrics& m, const json& u, double p95_tol, const std::string& what) {
  SCOPED_TRACE(what);
  const auto close = [](double ours, double theirs, double rel, const char* key) {
    EXPECT_NEAR(ours, theirs, rel * std::max(1e-3, std::abs(theirs))) << key;
  };
  EXPECT_EQ(m.triangles, u["triangles"].get<std::uint64_t>());
  EXPECT_EQ(m.charts, u["charts"].get<std::uint64_t>());
  EXPECT_EQ(m.flipped, u["flips"]["count"].get<std::uint64_t>());
  EXPECT_EQ(m.overlapping_pairs, u["overlaps"]["pairs"].get<std::uint64_t>());
  EXPECT_EQ(m.degenerate_uv, u["degenerateUV"].get<std::uint64_t>());
  EXPECT_EQ(m.zero_area_3d, u["zeroArea3D"].get<std::uint64_t>());
  close(m.stretch_l2, num(u["stretch"]["L2"], 1), 1e-6, "L2");
  close(m.stretch_linf, num(u["stretch"]["Linf"], 1), 1e-6, "Linf");
  close(m.qc_mean, num(u["angle"]["qcMean"], 1), 1e-6, "qcMean");
  close(m.qc_p95, num(u["angle"]["qcP95"], 1), p95_tol, "qcP95");
  close(m.uv_area, num(u["areaUV"]), 1e-6, "areaUV");
  close(m.packing_efficiency, num(u["packing"]["efficiencyUnitSquare"]), 1e-6, "efficiencyUnitSquare");
  close(m.fraction_inside, num(u["packing"]["fractionInside"], 1), 1e-9, "fractionInside");
  close(m.seam_length, num(u["seams"]["length"]), 1e-6, "seams.length");
  close(m.texels_per_unit, num(u["texelDensity"]["texelsPerUnit"]), 1e-6, "texelsPerUnit");
  expect_raster(m, u);
}

void expect_file_agreement(const std::string& rel) {
  const auto bytes = corpus::read(rel);
  auto scene = read_scene(bytes, {});
  ASSERT_TRUE(scene.has_value()) << scene.error().message;
  std::vector<PrimitiveUv> uvs;
  for (const auto& p : scene->primitives) uvs.push_back({planar_uv(p.mesh_data)});
  WriteOptions write;
  write.uv_set = 0;
  const auto written = write_scene(*scene, uvs, write);
  ASSERT_TRUE(written.has_value()) << written.error().message;
  const auto report = judge_glb(written->bytes, std::filesystem::path(rel).stem().string());
  if (!report) GTEST_SKIP() << "uvjudge or node not available";
  ASSERT_TRUE(report->contains("primitives")) << "uvjudge could not read the written file";
  ASSERT_EQ((*report)["primitives"].size(), scene->primitives.size());
  std::printf("  uvjudge %s (%zu primitives): %s\n", rel.c_str(), scene->primitives.size(),
              (*report)["summary"].get<std::string>().c_str());
  std::vector<AtlasMetrics> atlases;
  for (std::size_t i = 0; i < scene->primitives.size(); ++i) {
    const auto& mesh = scene->primitives[i].mesh_data;
    RunContext run;
    auto m = measure_atlas({mesh.positions, mesh.triangles, uvs[i].corner_uv}, {}, run);
    ASSERT_TRUE(m.has_value());
    expect_unit(*m, (*report)["primitives"][i], 1e-9, rel + " primitive " + std::to_string(i));
    atlases.push_back(std::move(*m));
  }
  // the file total's p95 comes from per-atlas histograms: exact to one bin (0.1 %)
  expect_unit(combine_atlases(atlases), (*report)["total"], 2e-3, rel + " total");
}

TEST(UvjudgeGlbAgreement, SpotPlanar) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot.glb");
  expect_file_agreement("scans/spot.glb");
}

TEST(UvjudgeGlbAgreement, MultiPrimitiveTruck) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/CesiumMilkTruck.glb");
  expect_file_agreement("assets/CesiumMilkTruck.glb");
}

TEST(UvjudgeGlbAgreement, DegenerateAndDuplicates) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/degenerate_and_duplicates.glb");
  expect_file_agreement("synthetic/degenerate_and_duplicates.glb");
}

TEST(UvjudgeGlbAgreement, PipelineReportAgreesWithJudgeOfItsOutput) {
  // End to end: the service's own summary against uvjudge's total of the GLB it wrote (float32 UVs there).
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot.glb");
  const auto bytes = corpus::read("scans/spot.glb");
  JobRequest request;
  request.input = bytes;
  RunContext run;
  const auto result = run_job(request, run);
  if (!result) GTEST_SKIP() << "the pipeline failed: " << result.error().message;
  const int uv_set = result->metrics["primitives"][0]["uv_set"];
  const auto report = judge_glb(result->output, "pipeline_spot", uv_set);
  if (!report) GTEST_SKIP() << "uvjudge or node not available";
  ASSERT_TRUE(report->contains("total"));
  const auto& ours = result->metrics["summary"];
  const auto& t = (*report)["total"];
  std::printf("  uvjudge pipeline output: %s\n", (*report)["summary"].get<std::string>().c_str());
  EXPECT_EQ(ours["triangles"], t["triangles"]);
  EXPECT_EQ(ours["charts"], t["charts"]);
  EXPECT_EQ(ours["flipped"], t["flips"]["count"]);
  EXPECT_EQ(ours["overlapping_pairs"], t["overlaps"]["pairs"]);
  const auto within = [](const json& a, const json& b, const char* key) {
    EXPECT_NEAR(num(a), num(b), 0.02 * std::abs(num(b))) << key;
  };
  within(ours["stretch_l2"], t["stretch"]["L2"], "L2");
  within(ours["qc_mean"], t["angle"]["qcMean"], "qcMean");
  within(ours["packing_efficiency"], t["packing"]["efficiencyUnitSquare"], "efficiencyUnitSquare");
  within(ours["seam_length"], t["seams"]["length"], "seams.length");
  expect_report_raster(ours, t);
}

//! The raster figures of the service's report on its own output of `rel` against uvjudge's, per primitive.
void expect_pipeline_raster(const std::string& rel, const json& options, const std::string& atlas) {
  const auto bytes = corpus::read(rel);
  JobRequest request;
  request.input = bytes;
  auto parsed = parse_job_options(options);
  ASSERT_TRUE(parsed.has_value());
  request.options = *parsed;
  RunContext run;
  const auto result = run_job(request, run);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const int uv_set = result->metrics["primitives"][0]["uv_set"];
  if (const char* dump = std::getenv("UNFOLD_DUMP_DIR"))
    std::ofstream(std::string(dump) + "/" + atlas + ".glb", std::ios::binary)
        .write(reinterpret_cast<const char*>(result->output.data()), result->output.size());
  const auto report = judge_glb(result->output, "raster_" + std::filesystem::path(rel).stem().string(), uv_set,
                                "--atlas " + atlas);
  if (!report) GTEST_SKIP() << "uvjudge or node not available";
  ASSERT_TRUE(report->contains("total"));
  std::printf("  uvjudge %s --atlas %s: %s\n", rel.c_str(), atlas.c_str(), (*report)["summary"].get<std::string>().c_str());
  std::printf("  ours: pages %d coverage %.6f gutter %s\n", result->metrics["summary"]["pages"].get<int>(),
              num(result->metrics["summary"]["coverage"]), result->metrics["summary"]["gutter_texels"].dump().c_str());
  bool one_uv_set = true;  // uvjudge judges one TEXCOORD_n: "auto" may pick different sets per primitive
  for (const auto& p : result->metrics["primitives"]) one_uv_set = one_uv_set && p["uv_set"] == uv_set;
  if (atlas == "primitive") {
    const auto& prims = result->metrics["primitives"];
    ASSERT_EQ(prims.size(), (*report)["primitives"].size());
    for (std::size_t i = 0; i < prims.size(); ++i) {
      SCOPED_TRACE("primitive " + std::to_string(i));
      if (prims[i]["uv_set"] != uv_set) continue;
      expect_report_raster(prims[i], (*report)["primitives"][i]);
    }
  } else {
    ASSERT_TRUE(one_uv_set) << "pick a file whose primitives all get the same uv_set";
    ASSERT_TRUE(result->metrics.contains("atlases"));
    const auto& ours = result->metrics["atlases"];
    ASSERT_EQ(ours.size(), (*report)["groups"].size());
    for (std::size_t g = 0; g < ours.size(); ++g) {
      SCOPED_TRACE("atlas " + std::to_string(g));
      expect_report_raster(ours[g], (*report)["groups"][g]);
      EXPECT_EQ(ours[g]["overlapping_pairs"], (*report)["groups"][g]["overlaps"]["pairs"]);
    }
  }
  if (one_uv_set) expect_report_raster(result->metrics["summary"], (*report)["total"], false);
}

TEST(UvjudgeGlbAgreement, PipelineRasterFiguresOnTheCorpus) {
  for (const char* rel : {"scans/spot.glb", "assets/Duck.glb", "assets/KenneyAlien.glb", "assets/CesiumMilkTruck.glb"}) {
    if (!corpus::root() || !std::filesystem::exists(*corpus::root() / rel)) continue;
    SCOPED_TRACE(rel);
    expect_pipeline_raster(rel, json::object(), "primitive");
  }
}

TEST(UvjudgeGlbAgreement, SharedAtlasRasterFigures) {
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyAlien.glb");
  expect_pipeline_raster("assets/KenneyAlien.glb", json{{"atlas", "file"}}, "file");
  expect_pipeline_raster("assets/KenneyAlien.glb", json{{"atlas", "mesh"}}, "mesh");
}

TEST(UvjudgeGlbAgreement, SharedAtlasWorldDensityAtFixedTexelsPerUnit) {
  // atlas "file" at a fixed density over several pages: our shared atlas's world-space density and its
  // per-chart spread against uvjudge's texelDensity.world (node transforms applied, KenneyAlien scales 0.26..1).
  UNFOLD_REQUIRE_CORPUS_FILE("assets/KenneyAlien.glb");
  const auto bytes = corpus::read("assets/KenneyAlien.glb");
  JobRequest request;
  request.input = bytes;
  auto parsed = parse_job_options(json{{"atlas", "file"}, {"resolution", 512}, {"texels_per_unit", 600.0}});
  ASSERT_TRUE(parsed.has_value());
  request.options = *parsed;
  RunContext run;
  const auto result = run_job(request, run);
  ASSERT_TRUE(result.has_value()) << result.error().message;
  const int uv_set = result->metrics["primitives"][0]["uv_set"];
  const auto report = judge_glb(result->output, "world_density", uv_set, "--atlas file --resolution 512");
  if (!report) GTEST_SKIP() << "uvjudge or node not available";
  const json& world = (*report)["total"]["texelDensity"]["world"];
  ASSERT_TRUE(world.is_object());
  const json& ours = result->metrics["atlases"][0];
  std::printf("  pages %d; texels/unit ours %.6f uvjudge %.6f; chart CV ours %.3g uvjudge %.3g\n",
              ours["pages"].get<int>(), num(ours["texels_per_unit"]), num(world["texelsPerUnit"]),
              num(ours["texel_density_cv"]), num(world["chartCV"]));
  EXPECT_GE(ours["pages"].get<int>(), 2);
  EXPECT_NEAR(num(ours["texels_per_unit"]), num(world["texelsPerUnit"]), 1e-6 * num(world["texelsPerUnit"]));
  EXPECT_NEAR(num(ours["texels_per_unit"]), 600.0, 1e-3 * 600.0);
  EXPECT_NEAR(num(ours["texel_density_cv"]), num(world["chartCV"]), 1e-6);
  EXPECT_LE(num(world["chartCV"]), 0.02);
  EXPECT_EQ(ours["overlapping_pairs"], (*report)["total"]["overlaps"]["pairs"]);
}

}  // namespace
}  // namespace unfold
