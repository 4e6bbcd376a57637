// POST /v1/unwrap: a small job answered in the same request. It is admitted, stored and queued exactly like
// POST /v1/jobs (so it waits for a worker like any job), then the handler waits for its end and answers the
// result itself; the metrics stay at the job's URL, named by a Link header.
#include <string>

#include "http_reply.h"
#include "stream_routes.h"
#include "triangle_count.h"

namespace unfold::server {
namespace {

//! How long one wait for the job lasts before the handler checks again that the server is not stopping.
constexpr std::chrono::milliseconds kWaitSlice{1000};

BodyCheck sync_limit(const RouteContext& context) {
  const std::uint64_t limit = context.sync_max_triangles;
  return [limit](std::string_view body) -> std::optional<ApiError> {
    const auto triangles = declared_triangles(body);
    if (!triangles || *triangles <= limit) return std::nullopt;
    return api_error(ApiErrc::too_many_triangles,
                     "the model declares " + std::to_string(*triangles) +
                         " triangles; POST /v1/unwrap answers synchronously for at most " +
                         std::to_string(limit) + ": submit it to POST /v1/jobs instead");
  };
}

//! Waits for the job's end (or the server's stop: nullopt).
std::optional<JobStatus> wait_finished(const RouteContext& context, const std::string& id) {
  for (;;) {
    const std::uint64_t sequence = context.events->sequence();
    auto status = lookup_job(context, id);
    if (!status || is_finished(status->state)) return status;
    if (context.events->closed()) return std::nullopt;
    context.events->wait(sequence, kWaitSlice);
  }
}

void answer_result(const RouteContext& context, const JobStatus& status, httplib::Response& res) {
  const std::string self = "/v1/jobs/" + status.id;
  res.set_header("Location", self);
  res.set_header("Link", "<" + self + "/metrics>; rel=\"metrics\", <" + self + ">; rel=\"status\"");
  if (status.state != JobState::succeeded) {
    const Error error = status.error.value_or(Error{Errc::internal, "the job ended without a result", {}});
    return send_error(res, api_error(error));
  }
  auto result = context.store.read_result(status.id);
  if (!result) return send_error(res, api_error(result.error()));
  res.status = kStatusOk;
  context.state->metrics.add_bytes_out(result->bytes.size());
  res.set_content(std::move(result->bytes),
                  result->name == "result.gltf" ? "model/gltf+json" : "model/gltf-binary");
}

void post_unwrap(const RouteContext& context, const httplib::Request& req, httplib::Response& res,
                 const httplib::ContentReader& reader) {
  const auto admitted = admit_job(context, req, res, reader, sync_limit(context));
  if (!admitted) return;
  if (admitted->replayed) res.set_header("Idempotent-Replayed", "true");
  const auto finished = wait_finished(context, admitted->status.id);
  if (!finished) {
    res.set_header("Location", "/v1/jobs/" + admitted->status.id);
    return send_error(res, api_error(ApiErrc::unavailable,
                                     "the server is shutting down; the job stays queued at its Location"));
  }
  answer_result(context, *finished, res);
}

}  // namespace

void install_unwrap_route(httplib::Server& http, const RouteContext& context) {
  const RouteContext* ctx = &context;
  http.Post("/v1/unwrap",
            [ctx](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
              try {
                post_unwrap(*ctx, req, res, reader);
              } catch (...) {
                send_error(res, api_error(Error{Errc::internal, "unexpected failure", {}}));
              }
            });
}

}  // namespace unfold::server
