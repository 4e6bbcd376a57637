// The method registry: names round-trip and parameterize dispatches to the method.
#include "param/param.h"

#include <gtest/gtest.h>

#include "support/fixtures.h"

namespace unfold {
namespace {

TEST(Param, NamesRoundTrip) {
  auto options = method_from_name("lscm");
  ASSERT_TRUE(options);
  EXPECT_EQ(method_name(*options), "lscm");
  EXPECT_TRUE(std::get<LscmOptions>(*options).preserve_area);
}

TEST(Param, UnknownMethodNamesTheKnownOnes) {
  auto options = method_from_name("abf++");
  ASSERT_FALSE(options);
  EXPECT_EQ(options.error().code, Errc::invalid_argument);
  EXPECT_NE(options.error().message.find("lscm"), std::string::npos);
}

TEST(Param, ParameterizeDispatchesToLscm) {
  const TriangleMesh mesh = fixtures::hemisphere(6, 12);
  Chart chart{mesh.positions, mesh.triangles, {}, {}};
  RunContext run;
  auto via_variant = parameterize(chart, MethodOptions{LscmOptions{}}, run);
  auto direct = lscm(chart, LscmOptions{}, run);
  ASSERT_TRUE(via_variant && direct);
  ASSERT_EQ(via_variant->uv.size(), direct->uv.size());
  for (std::size_t i = 0; i < direct->uv.size(); ++i) EXPECT_EQ(via_variant->uv[i], direct->uv[i]);
}

}  // namespace
}  // namespace unfold
