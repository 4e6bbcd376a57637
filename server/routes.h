#pragma once
//! The HTTP routes of proto/openapi.json. Handlers are thin: validate, store, enqueue, answer. They never
//! throw; every error is the JSON of proto/schemas/error.schema.json with a status from error_mapping.h.

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string_view>

#include "common/result.h"
#include "common/run_context.h"
#include "job_queue.h"
#include "job_store.h"
#include "pipeline/pipeline.h"

namespace httplib {
class Server;
}

namespace unfold::server {

//! Runs one job; the real one is unfold::run_job, tests pass fakes.
using JobRunner = std::function<Result<JobResult>(const JobRequest& request, RunContext& run)>;

//! What the routes need, passed in; the owner keeps all of it alive for as long as the HTTP server runs.
struct RouteContext {
  JobQueue& queue;
  const JobStore& store;
  JobRunner runner;
  std::size_t max_body_bytes = 256u << 20;  //!< larger bodies are refused with too_large
};

//! The status document of proto/schemas/job_status.schema.json (also what status.json holds).
nlohmann::json status_document(const JobStatus& status);

//! Which input a request body holds, from its magic bytes and, failing that, its Content-Type. Errors:
//! invalid_argument for an empty body, unsupported for anything that is not GLB, glTF JSON or Draco,
//! malformed_input for a GLB whose header contradicts the body.
Status check_input(std::string_view body, std::string_view content_type);

//! Registers every route, plus the JSON error and exception handlers, on `http`. `context` must outlive it.
//! It ends with catch-all routes (404 / 405), so routes added to `http` afterwards are never reached.
void install_routes(httplib::Server& http, const RouteContext& context);

}  // namespace unfold::server
