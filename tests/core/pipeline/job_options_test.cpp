#include "pipeline/job_options.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace unfold {
namespace {

TEST(JobOptions, DefaultsWhenEmpty) {
  auto options = parse_job_options(nlohmann::json::object());
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->pack.resolution, 1024);
  EXPECT_EQ(options->pack.padding, 2);
  EXPECT_EQ(options->output.uv_set, -1);
  EXPECT_EQ(method_name(options->method), "bff");
  EXPECT_EQ(options->output.container, OutputContainer::glb);
}

TEST(JobOptions, QueryPairsAreTyped) {
  auto options = parse_job_options(std::map<std::string, std::string>{
      {"resolution", "2048"}, {"padding", "4"}, {"uv_set", "3"}, {"method", "lscm"}, {"format", "gltf"}});
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->pack.resolution, 2048);
  EXPECT_EQ(options->pack.padding, 4);
  EXPECT_EQ(options->output.uv_set, 3);
  EXPECT_EQ(options->output.container, OutputContainer::gltf_embedded);
}

TEST(JobOptions, ErrorsNameTheKey) {
  const std::map<std::string, std::string> bad[] = {
      {{"resolution", "abc"}}, {{"resolution", "8"}}, {{"padding", "-1"}},   {{"uv_set", "x"}},
      {{"method", "magic"}},   {{"format", "obj"}},   {{"colour", "blue"}},  {{"resolution", "16"}, {"padding", "8"}}};
  for (const auto& pairs : bad) {
    auto options = parse_job_options(pairs);
    ASSERT_FALSE(options) << pairs.begin()->first;
    EXPECT_EQ(options.error().code, Errc::invalid_argument);
    EXPECT_NE(options.error().message.find(pairs.begin()->first == "resolution" && pairs.size() == 2
                                               ? "padding"
                                               : pairs.begin()->first),
              std::string::npos)
        << options.error().message;
  }
}

TEST(JobOptions, CanonicalJsonRoundTrips) {
  auto options = parse_job_options(std::map<std::string, std::string>{{"padding", "5"}, {"uv_set", "auto"}});
  ASSERT_TRUE(options);
  auto again = parse_job_options(to_json(*options));
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(to_json(*again), to_json(*options));
}

TEST(JobOptions, EveryMethodByName) {
  for (const char* name : {"lscm", "tutte", "floater", "harmonic", "scp", "hybrid"}) {
    auto options = parse_job_options(std::map<std::string, std::string>{{"method", name}});
    ASSERT_TRUE(options) << name << ": " << options.error().message;
    EXPECT_EQ(method_name(options->method), name);
  }
}

TEST(JobOptions, BoundaryAppliesToFixedBoundaryMethods) {
  // "boundary" sorts before "method": it must still reach the method's options.
  auto tutte = parse_job_options(std::map<std::string, std::string>{{"method", "tutte"}, {"boundary", "square"}});
  ASSERT_TRUE(tutte) << tutte.error().message;
  EXPECT_EQ(std::get<TutteOptions>(tutte->method).boundary, BoundaryShape::square);
  auto floater = parse_job_options(nlohmann::json{{"boundary", "circle"}, {"method", "floater"}});
  ASSERT_TRUE(floater) << floater.error().message;
  EXPECT_EQ(std::get<FloaterOptions>(floater->method).boundary, BoundaryShape::circle);
  auto harmonic = parse_job_options(nlohmann::json{{"boundary", "square"}, {"method", "harmonic"}});
  ASSERT_TRUE(harmonic) << harmonic.error().message;
  EXPECT_EQ(std::get<HarmonicOptions>(harmonic->method).boundary, BoundaryShape::square);
}

TEST(JobOptions, BoundaryIsRejectedElsewhere) {
  for (const auto& pairs : {std::map<std::string, std::string>{{"method", "lscm"}, {"boundary", "circle"}},
                            std::map<std::string, std::string>{{"boundary", "square"}},  // default method lscm
                            std::map<std::string, std::string>{{"method", "scp"}, {"boundary", "circle"}},
                            std::map<std::string, std::string>{{"method", "tutte"}, {"boundary", "disk"}}}) {
    auto options = parse_job_options(pairs);
    ASSERT_FALSE(options);
    EXPECT_EQ(options.error().code, Errc::invalid_argument);
    EXPECT_NE(options.error().message.find("boundary"), std::string::npos) << options.error().message;
  }
}

TEST(JobOptions, CanonicalJsonHasBoundaryOnlyWhereItApplies) {
  auto tutte = parse_job_options(std::map<std::string, std::string>{{"method", "tutte"}});
  ASSERT_TRUE(tutte);
  EXPECT_EQ(to_json(*tutte).at("boundary"), "circle");  // the default, filled in
  auto square = parse_job_options(std::map<std::string, std::string>{{"method", "harmonic"}, {"boundary", "square"}});
  ASSERT_TRUE(square);
  EXPECT_EQ(to_json(*square).at("boundary"), "square");
  auto again = parse_job_options(to_json(*square));
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(to_json(*again), to_json(*square));
  for (const char* name : {"lscm", "scp"}) {
    auto options = parse_job_options(std::map<std::string, std::string>{{"method", name}});
    ASSERT_TRUE(options);
    EXPECT_FALSE(to_json(*options).contains("boundary")) << name;
    auto round = parse_job_options(to_json(*options));
    ASSERT_TRUE(round) << round.error().message;
  }
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

TEST(JobOptions, PackerOptionsFromQueryPairs) {
  auto options = parse_job_options(std::map<std::string, std::string>{
      {"rotation", "90"}, {"mip_levels", "3"}, {"block_align", "true"}});
  ASSERT_TRUE(options) << options.error().message;
  EXPECT_EQ(options->pack.rotation, PackRotation::quarter);
  EXPECT_EQ(options->pack.mip_levels, 3);
  EXPECT_TRUE(options->pack.block_align);
  const auto json = to_json(*options);
  EXPECT_EQ(json.at("rotation"), "90");
  EXPECT_EQ(json.at("mip_levels"), 3);
  EXPECT_EQ(json.at("block_align"), true);
  auto again = parse_job_options(json);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(to_json(*again), json);
}

TEST(JobOptions, PackerOptionDefaultsAndErrors) {
  auto defaults = parse_job_options(nlohmann::json::object());
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->pack.rotation, PackRotation::any);
  EXPECT_EQ(defaults->pack.mip_levels, 0);
  EXPECT_FALSE(defaults->pack.block_align);
  const std::map<std::string, std::string> bad[] = {
      {{"rotation", "45"}}, {{"mip_levels", "9"}}, {{"mip_levels", "-1"}}, {{"block_align", "maybe"}},
      {{"resolution", "64"}, {"padding", "4"}, {"mip_levels", "3"}}};
  for (const auto& pairs : bad) {
    auto options = parse_job_options(pairs);
    ASSERT_FALSE(options) << pairs.begin()->first;
    EXPECT_EQ(options.error().code, Errc::invalid_argument);
  }
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

TEST(JobOptions, SegmentationAutoOrNone) {
  auto none = parse_job_options(std::map<std::string, std::string>{{"segmentation", "none"}});
  ASSERT_TRUE(none);
  EXPECT_EQ(none->segment.mode, SegmentationMode::none);
  EXPECT_EQ(to_json(*none).at("segmentation"), "none");
  auto defaults = parse_job_options(nlohmann::json::object());
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->segment.mode, SegmentationMode::grow);
  EXPECT_EQ(to_json(*defaults).at("segmentation"), "auto");
  auto bad = parse_job_options(nlohmann::json{{"segmentation", "charts"}});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("segmentation"), std::string::npos);
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

TEST(JobOptions, CompressionAndDracoBits) {
  auto draco = parse_job_options(std::map<std::string, std::string>{
      {"compression", "draco"}, {"draco_uv_bits", "12"}, {"draco_position_bits", "20"}});
  ASSERT_TRUE(draco) << draco.error().message;
  EXPECT_EQ(draco->output.compression, OutputCompression::draco);
  EXPECT_EQ(draco->output.draco.uv_bits, 12);
  EXPECT_EQ(draco->output.draco.position_bits, 20);
  EXPECT_EQ(to_json(*draco).at("compression"), "draco");
  auto defaults = parse_job_options(nlohmann::json::object());
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->output.compression, OutputCompression::automatic);
  EXPECT_EQ(to_json(*defaults).at("compression"), "auto");
  for (const auto& bad : {nlohmann::json{{"compression", "zip"}}, nlohmann::json{{"draco_uv_bits", 3}},
                          nlohmann::json{{"draco_normal_bits", 25}}}) {
    auto options = parse_job_options(bad);
    ASSERT_FALSE(options) << bad.dump();
    EXPECT_NE(options.error().message.find(bad.begin().key()), std::string::npos) << options.error().message;
  }
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

TEST(JobOptions, SegmentationLimitsFromJsonAndQueryPairs) {
  auto pairs = parse_job_options(std::map<std::string, std::string>{
      {"hard_angle", "60"}, {"max_stretch", "1.1"}, {"max_charts", "12"}});
  ASSERT_TRUE(pairs) << pairs.error().message;
  EXPECT_EQ(pairs->segment.hard_angle, 60.0);
  EXPECT_EQ(pairs->gate.max_stretch, 1.1);
  EXPECT_EQ(pairs->segment.max_charts, 12u);
  const auto canonical = to_json(*pairs);
  EXPECT_EQ(canonical.at("max_charts"), 12);
  auto back = parse_job_options(canonical);
  ASSERT_TRUE(back);
  EXPECT_EQ(to_json(*back), canonical);
  for (const auto& bad : {nlohmann::json{{"hard_angle", 0}}, nlohmann::json{{"max_stretch", 0.9}},
                          nlohmann::json{{"max_charts", -1}}, nlohmann::json{{"hard_angle", "sharp"}}}) {
    auto options = parse_job_options(bad);
    ASSERT_FALSE(options) << bad.dump();
    EXPECT_NE(options.error().message.find(bad.begin().key()), std::string::npos);
  }
}

TEST(JobOptions, MaxChartAspectIsZeroOrTwoToAThousand) {
  EXPECT_EQ(parse_job_options(nlohmann::json::object())->gate.max_chart_aspect, 8.0);
  auto pairs = parse_job_options(std::map<std::string, std::string>{{"max_chart_aspect", "12.5"}});
  ASSERT_TRUE(pairs) << pairs.error().message;
  EXPECT_EQ(pairs->gate.max_chart_aspect, 12.5);
  EXPECT_EQ(to_json(*pairs).at("max_chart_aspect"), 12.5);
  EXPECT_EQ(parse_job_options(nlohmann::json{{"max_chart_aspect", 0}})->gate.max_chart_aspect, 0.0);
  for (const auto& bad : {nlohmann::json{{"max_chart_aspect", 1.5}}, nlohmann::json{{"max_chart_aspect", -1}},
                          nlohmann::json{{"max_chart_aspect", 1001}}, nlohmann::json{{"max_chart_aspect", "long"}}}) {
    auto options = parse_job_options(bad);
    ASSERT_FALSE(options) << bad.dump();
    EXPECT_NE(options.error().message.find("max_chart_aspect"), std::string::npos);
  }
}

}  // namespace
}  // namespace unfold

namespace unfold {
namespace {

TEST(JobOptions, SeamsFromJsonQueryPairsAndCanonicalForm) {
  using nlohmann::json;
  struct Case {
    json value;
    bool uv0, normals, materials;
  };
  const Case cases[] = {{"none", false, false, false},
                        {"uv0", true, false, false},
                        {json::array({"uv0", "normals"}), true, true, false},
                        {json::array({"materials", "uv0", "normals"}), true, true, true},
                        {json::array(), false, false, false},
                        {json::array({"none"}), false, false, false}};
  for (const Case& c : cases) {
    auto options = parse_job_options(json{{"seams", c.value}});
    ASSERT_TRUE(options) << c.value.dump() << ": " << options.error().message;
    EXPECT_EQ(options->seams.uv0, c.uv0) << c.value.dump();
    EXPECT_EQ(options->seams.normals, c.normals) << c.value.dump();
    EXPECT_EQ(options->seams.materials, c.materials) << c.value.dump();
    auto back = parse_job_options(to_json(*options));  // canonical: an array in a fixed order
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(to_json(*back), to_json(*options));
  }
  EXPECT_EQ(to_json(JobOptions{}).at("seams"), json::array());
  auto query = parse_job_options(std::map<std::string, std::string>{{"seams", "normals,uv0"}});
  ASSERT_TRUE(query) << query.error().message;
  EXPECT_TRUE(query->seams.uv0 && query->seams.normals && !query->seams.materials);
  EXPECT_EQ(to_json(*query).at("seams"), json::array({"uv0", "normals"}));
  auto single = parse_job_options(std::map<std::string, std::string>{{"seams", "normals"}});
  ASSERT_TRUE(single) << single.error().message;
  EXPECT_TRUE(!single->seams.uv0 && single->seams.normals);
}

TEST(JobOptions, BadSeamsPointAtSeams) {
  using nlohmann::json;
  for (const json& bad : {json("uv1"), json(3), json::array({"uv0", "uv0"}), json::array({"none", "uv0"}),
                          json::array({"uv0", json::array({"normals"})}), json("UV0")}) {
    auto options = parse_job_options(json{{"seams", bad}});
    ASSERT_FALSE(options) << bad.dump();
    EXPECT_EQ(options.error().code, Errc::invalid_argument);
    EXPECT_EQ(options.error().pointer, "/seams") << bad.dump();
    EXPECT_NE(options.error().message.find("'seams'"), std::string::npos) << options.error().message;
  }
  for (const char* text : {"uv0,", "uv0,colors", ",", ""}) {
    auto options = parse_job_options(std::map<std::string, std::string>{{"seams", text}});
    ASSERT_FALSE(options) << text;
    EXPECT_EQ(options.error().pointer, "/seams") << text;
  }
}

}  // namespace
}  // namespace unfold
