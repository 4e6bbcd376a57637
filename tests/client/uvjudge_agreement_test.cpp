// `unfold local` end to end, judged by the independent uvjudge on corpus files: the judge's validator,
// preservation, flip, overlap and gutter checks, and the service's own metrics against the judge's (counts
// exactly; L2 stretch, qc mean and packing efficiency within 2%).
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/corpus.h"
#include "support/uvjudge_runner.h"

namespace unfold {
namespace {

void expect_within(double ours, double theirs, double relative, const char* what) {
  EXPECT_NEAR(ours, theirs, relative * std::abs(theirs)) << what;
}

// uvjudge's entry for glTF mesh/primitive, if it judged it.
std::optional<nlohmann::json> find_primitive(const nlohmann::json& report, int mesh, int primitive) {
  for (const auto& entry : report.at("primitives"))
    if (entry.at("mesh") == mesh && entry.at("primitive") == primitive) return entry;
  return std::nullopt;
}

// Our figures (a summary or primitive object) against uvjudge's (a total or primitive Unit).
void expect_agreement(const nlohmann::json& ours, const nlohmann::json& theirs) {
  EXPECT_EQ(theirs.at("flips").at("count"), 0);
  EXPECT_EQ(theirs.at("overlaps").at("pairs"), 0);
  EXPECT_DOUBLE_EQ(theirs.at("packing").at("fractionInside").get<double>(), 1.0);
  const auto& gutter = theirs.at("gutter");
  if (gutter.is_object() && gutter.at("texels").is_number()) {
    EXPECT_GE(gutter.at("texels").get<double>(), 2.0);
  }

  EXPECT_EQ(ours.at("triangles"), theirs.at("triangles"));
  EXPECT_EQ(ours.at("charts"), theirs.at("charts"));
  EXPECT_EQ(ours.at("flipped"), theirs.at("flips").at("count"));
  EXPECT_EQ(ours.at("overlapping_pairs"), theirs.at("overlaps").at("pairs"));
  expect_within(ours.at("stretch_l2"), theirs.at("stretch").at("L2"), 0.02, "L2 stretch");
  expect_within(ours.at("qc_mean"), theirs.at("angle").at("qcMean"), 0.02, "qc mean");
  expect_within(ours.at("packing_efficiency"), theirs.at("packing").at("efficiencyUnitSquare"), 0.02,
                "packing efficiency");
}

class JudgeAgreement : public testing::TestWithParam<std::string> {};

TEST_P(JudgeAgreement, MetricsMatchUvjudge) {
  UNFOLD_REQUIRE_CORPUS_FILE(GetParam());
  if (!corpus::uvjudge()) GTEST_SKIP() << "node or uvjudge not available";
  const auto input = *corpus::root() / GetParam();
  const auto stem = std::filesystem::temp_directory_path() /
                    ("unfold_judge_" + std::to_string(std::hash<std::string>{}(GetParam())));
  const auto out = stem.string() + ".glb", metrics_path = stem.string() + ".json";
  const std::string command = std::string("'") + UNFOLD_CLI + "' local '" + input.string() + "' -o '" + out +
                              "' --metrics '" + metrics_path + "' --quiet";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const auto metrics = nlohmann::json::parse(corpus::read_file(metrics_path));
  std::filesystem::remove(metrics_path);
  // uvjudge judges one TEXCOORD index at a time: run it once per index the job wrote, and compare the
  // primitives that got that index (and the file totals when there is only one).
  std::set<int> uv_sets;
  for (const auto& primitive : metrics.at("primitives")) uv_sets.insert(primitive.at("uv_set").get<int>());
  for (const int uv_set : uv_sets) {
    auto report = corpus::run_uvjudge(out, uv_set, 1024, input);
    ASSERT_TRUE(report) << "uvjudge did not run";
    EXPECT_EQ(report->at("validation").at("numErrors"), 0) << report->at("validation").dump();
    EXPECT_TRUE(report->at("preservation").at("preserved").get<bool>()) << report->at("preservation").at("totals");
    for (const auto& ours : metrics.at("primitives")) {
      if (ours.at("uv_set") != uv_set) continue;
      const auto theirs = find_primitive(*report, ours.at("mesh"), ours.at("primitive"));
      ASSERT_TRUE(theirs) << "uvjudge has no primitive " << ours.at("mesh") << "/" << ours.at("primitive");
      expect_agreement(ours, *theirs);
    }
    if (uv_sets.size() == 1) expect_agreement(metrics.at("summary"), report->at("total"));
  }
  std::filesystem::remove(out);
}

INSTANTIATE_TEST_SUITE_P(Corpus, JudgeAgreement,
                         testing::Values("assets/Duck.glb", "assets/CesiumMan.glb", "assets/Fox.glb", "assets/WaterBottle.glb",
                                         "assets/FlightHelmet/FlightHelmet.gltf", "scans/stanford_bunny.glb",
                                         "assets/MorphStressTest.gltf", "assets/KenneyCakeBirthday.glb",
                                         "draco/CesiumMilkTruck_draco.glb", "scans/spot.glb",
                                         "synthetic/genus3_triple_torus.glb", "synthetic/disc_with_holes.glb",
                                         "synthetic/strip_and_fan.glb"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace unfold
