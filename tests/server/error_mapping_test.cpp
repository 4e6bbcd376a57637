// Error codes to statuses, and every error body the server can produce against error.schema.json.
#include "server/error_mapping.h"

#include <gtest/gtest.h>

#include "support/json_schema.h"

namespace unfold::server {
namespace {

constexpr Errc kAllErrc[] = {Errc::invalid_argument, Errc::malformed_input, Errc::unsupported,
                             Errc::unprocessable,    Errc::too_large,       Errc::cancelled,
                             Errc::timeout,          Errc::internal};
constexpr ApiErrc kAllApiErrc[] = {
    ApiErrc::not_found,          ApiErrc::not_ready,   ApiErrc::queue_full,
    ApiErrc::method_not_allowed, ApiErrc::bad_request, ApiErrc::unauthorized,
    ApiErrc::too_many_uploads,   ApiErrc::unavailable, ApiErrc::too_many_triangles};

TEST(ErrorMapping, CoreCodesMapToTheDocumentedStatuses) {
  EXPECT_EQ(http_status(Errc::invalid_argument), 400);
  EXPECT_EQ(http_status(Errc::malformed_input), 400);
  EXPECT_EQ(http_status(Errc::unsupported), 415);
  EXPECT_EQ(http_status(Errc::unprocessable), 422);
  EXPECT_EQ(http_status(Errc::too_large), 413);
  EXPECT_EQ(http_status(Errc::internal), 500);
  EXPECT_EQ(http_status(ApiErrc::not_found), 404);
  EXPECT_EQ(http_status(ApiErrc::not_ready), 409);
  EXPECT_EQ(http_status(ApiErrc::queue_full), 503);
  EXPECT_EQ(http_status(ApiErrc::unauthorized), 401);
  EXPECT_EQ(http_status(ApiErrc::too_many_uploads), 503);
  EXPECT_EQ(http_status(ApiErrc::unavailable), 503);
  EXPECT_EQ(http_status(ApiErrc::too_many_triangles), 422);
  EXPECT_EQ(api_errc_name(ApiErrc::too_many_triangles), "too_large");
  EXPECT_EQ(job_failed_error(Error{Errc::unprocessable, "x", {}}).status, 409);
  EXPECT_EQ(job_failed_error(Error{Errc::unprocessable, "x", {}}).code, "unprocessable");
}

TEST(ErrorMapping, EveryErrorBodyMatchesTheSchema) {
  const auto check = [](const ApiError& error) {
    const auto body = error_body(error);
    const auto violations = unfold::testing::validate_against("schemas/error.schema.json", body);
    EXPECT_TRUE(violations.empty()) << body.dump() << ::testing::PrintToString(violations);
    EXPECT_GE(error.status, 400);
    EXPECT_LT(error.status, 600);
  };
  for (Errc code : kAllErrc) check(api_error(Error{code, "message", "/meshes/0"}));
  for (ApiErrc code : kAllApiErrc) check(api_error(code, "message"));
  for (int status : {400, 404, 405, 413, 414, 500, 503}) {
    check(error_for_status(status));
    EXPECT_EQ(error_for_status(status).status, status);
  }
  EXPECT_EQ(error_for_status(413).code, "too_large");
  EXPECT_FALSE(error_body(api_error(ApiErrc::not_found, "m"))["error"].contains("pointer"));
}

}  // namespace
}  // namespace unfold::server
