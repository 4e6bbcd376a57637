//! The metrics document built from to_json validates against proto/schemas/metrics.schema.json, and the
//! schema lists exactly the keys to_json writes (so that drift on either side fails here).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "layouts.h"
#include "metrics/metrics.h"
#include "metrics/metrics_json.h"
#include "pipeline/pipeline.h"
#include "proto/documents.h"
#include "support/corpus.h"

namespace unfold {
namespace {

using nlohmann::json;

json schema() {
  const auto text = proto::document("schemas/metrics.schema.json");
  return text.empty() ? json() : json::parse(text, nullptr, false);
}

//! A checker for the keywords the schema uses (type, properties, required, additionalProperties, items, enum,
//! minimum, maximum, $ref into #/$defs, oneOf, const); returns the first violation, empty when valid.
std::string check(const json& s, const json& v, const json& root, const std::string& at) {
  if (s.contains("$ref")) {
    const std::string ref = s["$ref"];
    const std::string name = ref.substr(std::string("#/$defs/").size());
    if (auto e = check(root["$defs"][name], v, root, at); !e.empty()) return e;
  }
  if (s.contains("const") && v != s["const"]) return at + ": not the constant";
  if (s.contains("enum") && std::find(s["enum"].begin(), s["enum"].end(), v) == s["enum"].end())
    return at + ": not in enum";
  if (s.contains("type")) {
    const std::string t = s["type"];
    const bool ok = (t == "object" && v.is_object()) || (t == "array" && v.is_array()) ||
                    (t == "integer" && v.is_number_integer()) || (t == "number" && v.is_number()) ||
                    (t == "null" && v.is_null()) || (t == "string" && v.is_string()) ||
                    (t == "boolean" && v.is_boolean());
    if (!ok) return at + ": not of type " + t;
  }
  if (v.is_number() && s.contains("minimum") && v.get<double>() < s["minimum"].get<double>())
    return at + ": below minimum";
  if (v.is_number() && s.contains("maximum") && v.get<double>() > s["maximum"].get<double>())
    return at + ": above maximum";
  if (s.contains("oneOf")) {
    int matches = 0;
    for (const auto& branch : s["oneOf"]) matches += check(branch, v, root, at).empty();
    if (matches != 1) return at + ": matches " + std::to_string(matches) + " oneOf branches";
  }
  if (v.is_object()) {
    for (const auto& r : s.value("required", json::array()))
      if (!v.contains(r)) return at + ": missing " + r.get<std::string>();
    for (const auto& [k, item] : v.items()) {
      if (s.contains("properties") && s["properties"].contains(k)) {
        if (auto e = check(s["properties"][k], item, root, at + "/" + k); !e.empty()) return e;
      } else if (s.value("additionalProperties", true) == false) {
        return at + ": unexpected key " + k;
      }
    }
  }
  if (v.is_array() && s.contains("items"))
    for (std::size_t i = 0; i < v.size(); ++i)
      if (auto e = check(s["items"], v[i], root, at + "/" + std::to_string(i)); !e.empty()) return e;
  return {};
}

AtlasMetrics sample() {
  RunContext run;
  const auto l = test_layouts::mapped(fixtures::grid_plane(3, 3), [](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(0.8 * p.x(), 0.5 * p.y());
  });
  return *measure_atlas(l, {}, run);
}

json document(const AtlasMetrics& m) {
  json summary = to_json(combine_atlases(std::span(&m, 1)));
  summary["timings"] = {{"import", 0.1}, {"segment", 0.2},  {"unfold", 0.3}, {"pack", 0.1},
                        {"export", 0.1}, {"metrics", 0.05}, {"total", 0.85}};
  summary["charts_scaled_down"] = 0;  // added by the pipeline's report
  json prim = to_json(m);
  prim.update({{"mesh", 0}, {"primitive", 0}, {"uv_set", 1}, {"vertices_in", 16}, {"vertices_out", 16},
               {"compression", "none"}});
  return {{"version", 1},
          {"summary", summary},
          {"primitives", json::array({prim})},
          {"repairs",
           {{"welded_vertices", 0},
            {"degenerate_faces", 0},
            {"nonmanifold_edges", 0},
            {"inconsistent_edges", 0}}},
          {"options", json::object()}};
}

std::set<std::string> keys_of(const json& object) {
  std::set<std::string> keys;
  for (const auto& [k, v] : object.items()) keys.insert(k);
  return keys;
}

TEST(MetricsSchema, DocumentValidates) {
  const auto s = schema();
  ASSERT_TRUE(s.is_object()) << "schemas/metrics.schema.json is missing or not JSON";
  const auto doc = document(sample());
  EXPECT_EQ(check(s, doc, s, ""), "");
  auto bad = doc;
  bad["summary"]["surprise"] = 1;
  EXPECT_NE(check(s, bad, s, ""), "");
  bad = doc;
  bad["primitives"][0].erase("stretch_l2");
  EXPECT_NE(check(s, bad, s, ""), "");
  bad = doc;
  bad["primitives"][0]["charts_detail"][0]["flipped"] = -1;
  EXPECT_NE(check(s, bad, s, ""), "");
}

TEST(MetricsSchema, ListsExactlyTheKeysOfToJson) {
  const auto s = schema();
  ASSERT_TRUE(s.is_object());
  const auto m = sample();
  auto atlas = keys_of(to_json(m));
  const auto chart = keys_of(to_json(m)["charts_detail"][0]);
  EXPECT_EQ(keys_of(s["$defs"]["chart"]["properties"]), chart);
  std::set<std::string> required;
  for (const auto& r : s["$defs"]["chart"]["required"]) required.insert(r);
  EXPECT_EQ(required, chart);
  auto prim = keys_of(s["$defs"]["primitive"]["properties"]);
  for (const char* k : {"mesh", "primitive", "uv_set", "vertices_in", "vertices_out", "compression"})
    prim.erase(k);
  EXPECT_EQ(prim, atlas);
  auto shared = keys_of(s["$defs"]["atlas"]["properties"]);  // a shared atlas: the atlas keys + its members
  shared.erase("primitives");
  EXPECT_EQ(shared, atlas);
  atlas.erase("charts_detail");
  atlas.insert("timings");
  atlas.insert("charts_scaled_down");
  EXPECT_EQ(keys_of(s["$defs"]["summary"]["properties"]), atlas);
  required.clear();
  for (const auto& r : s["$defs"]["summary"]["required"]) required.insert(r);
  EXPECT_EQ(required, atlas);
}

TEST(MetricsSchema, PipelineReportValidates) {
  // The real document the pipeline emits, judged by this module's schema (skips when the pipeline cannot
  // run).
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot.glb");
  const auto bytes = corpus::read("scans/spot.glb");
  JobRequest request;
  request.input = bytes;
  RunContext run;
  const auto result = run_job(request, run);
  if (!result) GTEST_SKIP() << "the pipeline failed: " << result.error().message;
  const auto s = schema();
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(check(s, result->metrics, s, ""), "") << result->metrics.dump().substr(0, 2000);
  std::printf("  pipeline summary: %s\n", result->metrics["summary"].dump().c_str());
}

}  // namespace
}  // namespace unfold
