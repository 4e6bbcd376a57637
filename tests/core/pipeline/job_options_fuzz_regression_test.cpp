//! Inputs found by tests/fuzz/fuzz_job_options that once crashed parse_job_options (the originals are in
//! tests/fuzz/regressions/).

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pipeline/job_options.h"

namespace unfold {
namespace {

// job_options_invalid_utf8_value.txt: a query value with invalid UTF-8 made the error message's json::dump()
// throw type_error 316 out of the parser (std::terminate in the server).
TEST(JobOptionsFuzzRegression, InvalidUtf8ValueIsAnErrorNotAThrow) {
  const std::map<std::string, std::string> pairs{{"method", "lscm"},
                                                 {"format", "g\xff\xff\xff\xfflb"}};
  auto options = parse_job_options(pairs);
  ASSERT_FALSE(options);
  EXPECT_EQ(options.error().code, Errc::invalid_argument);
  EXPECT_NE(options.error().message.find("format"), std::string::npos) << options.error().message;
}

TEST(JobOptionsFuzzRegression, InvalidUtf8InEveryStringOptionIsAnError) {
  for (const char* key : {"method", "format", "uv_set", "boundary", "resolution"}) {
    auto options = parse_job_options(std::map<std::string, std::string>{{key, "\xc3\x28\xff"}});
    EXPECT_FALSE(options) << key;
  }
}

// Error messages end up in JSON responses: they must serialize even when the key itself is invalid UTF-8.
TEST(JobOptionsFuzzRegression, ErrorMessagesAreValidUtf8) {
  for (const std::string key : {"\xff", "a\xc3", "format\x80x"}) {
    auto options = parse_job_options(std::map<std::string, std::string>{{key, "1"}});
    ASSERT_FALSE(options) << key;
    EXPECT_NO_THROW((void)nlohmann::json(options.error().message).dump()) << options.error().message;
  }
  auto bad_value = parse_job_options(std::map<std::string, std::string>{{"method", "\xfe\xff"}});
  ASSERT_FALSE(bad_value);
  EXPECT_NO_THROW((void)nlohmann::json(bad_value.error().message).dump()) << bad_value.error().message;
}

}  // namespace
}  // namespace unfold
