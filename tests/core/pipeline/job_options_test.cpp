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
  EXPECT_EQ(method_name(options->method), "lscm");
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

}  // namespace
}  // namespace unfold
